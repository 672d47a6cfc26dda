"""Helpers shared by tables.py and plot.py for reading results/*/runs.csv rows."""
import csv
import math
import os
import random
import sys


def incomplete_mark(csv_path):
    """The text of the folder's runs.incomplete mark (a sweep that was killed, failed or is
    still running wrote fewer rows than it planned), or None for a finished sweep."""
    mark = os.path.join(os.path.dirname(os.path.abspath(csv_path)), "runs.incomplete")
    if not os.path.exists(mark):
        return None
    with open(mark) as f:
        return f.read()


def read_rows(csv_path, allow_incomplete=False):
    """The result rows of a runs.csv (or any results CSV beside one): None if it is missing or,
    unless allowed, if its sweep is not finished (a warning on stderr names the mark);
    --quick rows are smoke runs, never results, and are left out."""
    if not os.path.exists(csv_path):
        return None
    mark = incomplete_mark(csv_path)
    if mark is not None:
        state = dict(line.split(" = ", 1) for line in mark.splitlines() if " = " in line)
        note = (f"{state.get('status', 'unfinished')}, {state.get('runs_written', '?')} of "
                f"{state.get('runs_planned', '?')} runs written")
        print(f"warning: {csv_path}: incomplete sweep ({note}; "
              f"{os.path.join(os.path.dirname(csv_path), 'runs.incomplete')})", file=sys.stderr)
        if not allow_incomplete:
            return None
    with open(csv_path, newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("quick", "0") != "1"]


def by_round(rows):
    """Rows of a `rounds = N` config grouped by round, in order: [[round 0's rows], [round 1's
    rows], ...]; rows from before the column existed are one round."""
    rounds = {}
    for r in rows:
        rounds.setdefault(int(r.get("round") or 0), []).append(r)
    return [rounds[k] for k in sorted(rounds)]


def round_ratios(rows, first, second, value):
    """value(first row) / value(second row) in each round, first and second picking one row of a
    round's rows (None if absent): a speed ratio measured once per round in one process."""
    out = []
    for rs in by_round(rows):
        a, b = first(rs), second(rs)
        if a is not None and b is not None and value(b) > 0:
            out.append(value(a) / value(b))
    return out


def median(values):
    v = sorted(values)
    n = len(v)
    return None if n == 0 else (v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2]))


def key_values(text):
    """The k=v;k=v text of a `params` or `detail` column as a dict of strings."""
    return dict(p.split("=", 1) for p in (text or "").split(";") if "=" in p)


def detail(row, key):
    """A float from a row's `detail` column (key=value;key=value), or None."""
    value = key_values(row.get("detail")).get(key)
    return None if value is None else float(value)


def photon_phase(row):
    """A run's photon phase in seconds, all of it: photon tracing (trace_s) plus the store's
    build (build_s), which for octree_splat includes voxelizing the scene."""
    return float(row["trace_s"]) + float(row["build_s"])


def photon_phase_paper(row):
    """The photon phase as the paper's Figure 1 times it: trace and splat for the octree, with
    voxelizing (the scene's geometry alone, no photon) timed apart, as the paper gives its 3.5 s
    apart from the 59.5 s; the kd-tree's trace, balance and precompute are all of its phase."""
    return photon_phase(row) - (detail(row, "voxelize_s") or 0.0)


def param(row, name):
    """A store parameter of a row as a number: its param_<name> column (every parameter has one,
    defaults included). Rows written before those columns existed carry only the packed
    `params` text, which is parsed as k=v;k=v."""
    text = row.get("param_" + name)
    if text is None:
        text = key_values(row.get("params")).get(name)
    if text in (None, ""):
        return None
    value = float(text)
    return int(value) if value.is_integer() else value


def depth_sweep_points(data):
    """[(depth, splat photons/s, voxelize_s, ns_per_query)] sorted by depth, the best of each
    depth's repeats (fastest splat, voxelization and query each: the VM's speed drifts)."""
    best = {}
    for r in data:
        splat_s = detail(r, "splat_s")
        if not splat_s:
            continue
        depth = param(r, "depth")
        point = (int(r["photons_stored"]) / splat_s, detail(r, "voxelize_s"), float(r["ns_per_query"]))
        old = best.get(depth)
        best[depth] = point if old is None else (max(old[0], point[0]), min(old[1], point[1]), min(old[2], point[2]))
    return [(d,) + best[d] for d in sorted(best)]


# ---------------------------------------------------------------------------------------------
# Intervals over seeds and equal-time Pareto fronts (issue 11): every comparison carries its
# seed spread; one whose intervals overlap is "not resolved".

# Two-sided 95% Student t quantiles by degrees of freedom (n - 1 seeds).
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
       10: 2.228, 12: 2.179, 15: 2.131, 20: 2.086, 30: 2.042}


def t95(dof):
    """The 95% t quantile for dof degrees of freedom (the nearest tabulated below; 1.96 past 30)."""
    if dof >= 30:
        return 1.96 if dof > 30 else T95[30]
    return T95[max(k for k in T95 if k <= dof)]


def mean_ci(values):
    """(mean, half-width of the 95% interval) of a list of per-seed values; inf width for one."""
    n = len(values)
    if n == 0:
        return float("nan"), float("inf")
    mean = sum(values) / n
    if n == 1:
        return mean, float("inf")
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, t95(n - 1) * (var / n) ** 0.5


def run_time(row):
    """A run's whole time: photon tracing, store build and rendering."""
    return float(row["trace_s"]) + float(row["build_s"]) + float(row["render_s"])


def configurations(rows, store):
    """{configuration: [(time, relmse) per seed]} for one store's rows with an image error; a
    configuration is everything but the seed (parameters, photons, image and gather settings)."""
    out = {}
    for r in rows:
        if r["store"] != store or not r.get("relmse"):
            continue
        key = (r["params"], r["photons_emitted"], r["gather_rays"], r["spp"], r["width"], r["height"], r["pipeline"])
        out.setdefault(key, []).append((run_time(r), float(r["relmse"])))
    return out


def pareto_front(points):
    """The (time, error) points no other point beats in both, sorted by time."""
    front = []
    for t, e in sorted(points):
        if not front or e < front[-1][1]:
            front.append((t, e))
    return front


def time_to_error(front, target):
    """Time at which a front first reaches error <= target, interpolated log-log between the
    front's points; None when it never does."""
    for i, (t, e) in enumerate(front):
        if e <= target:
            if i == 0:
                return t
            t0, e0 = front[i - 1]
            a = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e))
            return math.exp(math.log(t0) + a * (math.log(t) - math.log(t0)))
    return None


def front_of_means(configs):
    return pareto_front([(sum(t for t, _ in v) / len(v), sum(e for _, e in v) / len(v)) for v in configs.values()])


def bootstrap_time_to_error(configs, target, rounds=1000, seed=1):
    """(estimate, low, high, reached) for a store's time to reach `target`: the estimate from the
    front of per-configuration means; the 95% interval from resampling each configuration's seeds
    with replacement (fixed seed: reproducible); `reached` the share of resamples that reach it
    (the interval is None when fewer than 95% do)."""
    rng = random.Random(seed)
    estimate = time_to_error(front_of_means(configs), target)
    samples, reached = [], 0
    for _ in range(rounds):
        resampled = {k: [rng.choice(v) for _ in v] for k, v in configs.items()}
        t = time_to_error(front_of_means(resampled), target)
        if t is not None:
            reached += 1
            samples.append(t)
    share = reached / rounds
    if share < 0.95:
        return estimate, None, None, share
    samples.sort()
    return estimate, samples[int(0.025 * len(samples))], samples[min(len(samples) - 1, int(0.975 * len(samples)))], share


def compare_intervals(a, b):
    """'a faster', 'b faster' or 'not resolved' for two (low, high) time intervals."""
    if a[0] is None or b[0] is None:
        return "not resolved"
    if a[1] < b[0]:
        return "a faster"
    if b[1] < a[0]:
        return "b faster"
    return "not resolved"
