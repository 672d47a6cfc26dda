#!/usr/bin/python3
"""Write results/TABLES.md: every claim of the paper (../shared/PAPER.md, Results) in a row with
the paper's figure, ours and the ratio, each computed from the CSVs under results/."""
import math
import os
import sys

from octgi_results import (bootstrap_time_to_error, by_round, compare_intervals, configurations, depth_sweep_points,
                           front_of_means, incomplete_mark, mean_ci, median, photon_phase, photon_phase_paper, read_rows,
                           round_ratios, run_time)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "results")
INCOMPLETE = set()  # result files whose sweep did not finish (runs.incomplete beside them)


def rows(rel):
    path = os.path.join(RES, rel)
    if incomplete_mark(path) is not None:
        INCOMPLETE.add(rel)
    return read_rows(path)  # None if missing or unfinished (runs.incomplete): never a partial sweep as a result


def f(x, digits=3):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def per_round_speedup(row, col):
    """'; per round Mx (lo-hi, N rounds)': kd_precomputed's time over this bench_stores row's,
    round by round, from the row's per-round ratio to its ratio_to row when that is
    kd_precomputed's (the ratio of best times may pair different rounds); '' otherwise."""
    path = {"ns_per_query_single": "single", "ns_per_query_batched": "batched"}.get(col)
    key = f"{path}_vs_ratio_to"
    if not path or row.get("ratio_to") != "kd_precomputed/own" or not row.get(key + "_min"):
        return ""
    m, lo, hi = (float(row[key + s]) for s in ("", "_min", "_max"))
    return f"; per round {1 / m:.1f}x ({1 / hi:.1f}-{1 / lo:.1f}, {row['rounds']} rounds)"


def faster_or_slower(paper_s, ours_s):
    """Ours against the paper's time: 'Nx faster', or 'Nx slower' where the paper's was shorter
    (never '0.9x faster')."""
    speedup = paper_s / ours_s
    return f"{speedup:.1f}x faster" if speedup >= 1 else f"{1 / speedup:.1f}x slower"


def against_floor(bench):
    """(ours, ratio) for the memory-floor row of TABLES, or None without a memory_floor row: the
    floor's single / batched ns per query (bench_stores --floor: one random cold line read per
    point), and the fastest octree_splat engine's and kd_precomputed's, each as a multiple of it."""
    floor = next((r for r in bench if r["store"] == "memory_floor"), None)
    if floor is None:
        return None
    octree = [r for r in bench if r["store"] == "octree_splat"]
    best = min(octree, key=lambda r: float(r["ns_per_query_batched"]), default=None)
    kd = next((r for r in bench if r["store"] == "kd_precomputed"), None)
    cols = ("ns_per_query_single", "ns_per_query_batched")
    fs, fb = (float(floor[c]) for c in cols)
    ours, ratio = [f"floor {fs:.0f} / {fb:.0f} ns"], []
    for r in (x for x in (best, kd) if x):
        label = f"{r['store']} {r['engine']}" if r is best else r["store"]
        s, b = (float(r[c]) for c in cols)
        ours.append(f"{label} {s:.0f} / {b:.0f} ns")
        ratio.append(f"{label} {s / fs:.1f}x / {b / fb:.1f}x")
    return "; ".join(ours), ("; ".join(ratio) + " the floor") if ratio else "-"


def term(r, name, signed=False):
    """Column `name` of row r with its 95% interval (column name_ci95), or '-' where it is empty."""
    if not r or not r.get(name):
        return "-"
    m, h = float(r[name]), r.get(name + "_ci95")
    body = f"{m:+.3f}" if signed else f(m)
    return body + (f" +- {float(h):.3f}" if signed and h else f" +- {f(float(h), 2)}" if h else "")


def speed_vs_error_rows(experiment, add, missing):
    """Equal-time fronts of one speed-vs-error experiment: each store's time to stated error
    levels, with bootstrap intervals over seeds, and the kd_precomputed / octree_splat verdict."""
    sve = rows(f"{experiment}/runs.csv")
    if sve:
        # Equal-time Pareto fronts per store, time to two error levels (2x and 4x the reference's
        # measured noise floor) interpolated on each front, with bootstrap intervals over seeds.
        stores = sorted({r["store"] for r in sve if r.get("relmse")})
        configs = {s: configurations(sve, s) for s in stores}
        seeds = {len(v) for c in configs.values() for v in c.values()}
        floors = [float(r["reference_noise"]) for r in sve if r.get("reference_noise")]
        floor = sum(floors) / len(floors) if floors else None
        # The levels: 2x and 4x the reference noise floor (what the issue asks; out of reach of a
        # sweep at fixed gather rays and spp), and 1.05x / 1.2x the worst store's best mean
        # error, the quality every store reaches in this sweep.
        worst_best = max(min(e for _, e in front_of_means(configs[s])) for s in stores) if stores else None
        levels = ([(level * floor, f"{level}x the reference noise {floor:.4f}") for level in (2, 4)] if floor else []) + \
                 ([(m * worst_best, f"{m}x the worst store's best mean") for m in (1.05, 1.2)] if worst_best else [])
        if levels:
            for target, label in levels:
                res = {s: bootstrap_time_to_error(configs[s], target) for s in stores}

                def show(s):
                    est, lo, hi, share = res[s]
                    if est is None:
                        return f"{s} not reached"
                    if lo is None:
                        return f"{s} {f(est)} s (reached in {100 * share:.0f}% of resamples)"
                    return f"{s} {f(est)} s [{f(lo)}, {f(hi)}]"
                ratio = "-"
                kd, oc = res.get("kd_precomputed"), res.get("octree_splat")
                if kd and oc and kd[0] and oc[0]:
                    verdict = compare_intervals(oc[1:3], kd[1:3])
                    ratio = f"{kd[0] / oc[0]:.2f}x kd_precomputed / octree_splat: " + (
                        "octree faster" if verdict == "a faster" else "kd faster" if verdict == "b faster" else "not resolved")
                add(f"Time to relMSE <= {target:.4f} ({label}), final gather, " +
                    (f"{min(seeds)}" if min(seeds) == max(seeds) else f"{min(seeds)}-{max(seeds)}") +
                    " seeds per point, 95% bootstrap intervals",
                    "kd-tree several times longer", "; ".join(show(s) for s in stores), ratio, f"{experiment}/runs.csv")
        else:
            missing("Time to comparable quality (needs reference_noise: re-run speed_vs_error)",
                    "kd-tree several times longer", f"{experiment}/runs.csv")
    else:
        missing("Time to comparable quality", "kd-tree several times longer", f"{experiment}/runs.csv")


def scene_table():
    """The scene x store table from results/scene_suite/SCENE/ (scripts/scene_suite): per store
    configuration its time (trace + build + render) and image relMSE, each a mean with its 95%
    interval over seeds, the leak (store_error.csv: the mean answer at points no light reaches,
    over the reachable points' mean reference) and the peak resident memory."""
    base = os.path.join(RES, "scene_suite")
    if not os.path.isdir(base):
        return []
    lines = ["", "## Scene x store", "",
             "`scripts/scene_suite` (config `experiments/configs/scene_suite.toml`); time = trace + build + render, "
             "relMSE against the scene's path-traced reference; mean +- 95% interval over seeds. Leak: the store's mean "
             "answer at surface points whose reference is exactly 0 (no light path reaches them: two_rooms' closet behind "
             "its 2 mm wall), over the reachable points' mean reference; '-' where every point is reachable.", "",
             "| scene | store | seeds | time s | relMSE | reference noise | leak (unreachable points) | peak RSS MiB | store MiB |",
             "|---|---|---|---|---|---|---|---|---|"]
    for scene in sorted(os.listdir(base)):
        runs = rows(f"scene_suite/{scene}/runs.csv")
        if not runs:
            continue
        split = {(r["store"], r["params"]): r for r in (rows(f"scene_suite/{scene}/store_error.csv") or []) if r["bin"] == "all"}
        groups = {}
        for r in runs:
            groups.setdefault((r["store"], r["params"]), []).append(r)
        for (store, params), rs in groups.items():
            t, th = mean_ci([run_time(r) for r in rs])
            e, eh = mean_ci([float(r["relmse"]) for r in rs if r.get("relmse")])
            se = split.get((store, params), {})
            unreachable = int(se.get("unreachable") or 0)
            leak = f"{float(se['leak']):.3g} ({unreachable})" if unreachable else "-"
            peak = [int(r["rss_peak_bytes"]) for r in rs if r.get("rss_peak_bytes")]
            lines.append(f"| {scene} | {store} {params} | {len(rs)} | {f(t)} +- {f(th, 2)} | {f(e)} +- {f(eh, 2)} | "
                         f"{f(float(rs[0]['reference_noise']), 2) if rs[0].get('reference_noise') else '-'} | {leak} | "
                         f"{max(peak) / 2**20:.0f} | {int(rs[0]['memory_bytes']) / 2**20:.1f} |")
    return lines


def against_kd_knn(r, k):
    """Store-error row r against kd_knn's row k of the same bin: '<=' (mean no worse) or 'worse',
    with ' (resolved)' where the two 95% intervals separate; '-' where either has no relMSE."""
    if not (r and k and r.get("relmse") and k.get("relmse")):
        return "-"
    m, h, km, kh = float(r["relmse"]), float(r["relmse_ci95"]), float(k["relmse"]), float(k["relmse_ci95"])
    v = compare_intervals((m - h, m + h), (km - kh, km + kh))
    return ("<=" if m <= km else "worse") + (" (resolved)" if v != "not resolved" else "")


def variants_table():
    """octree_splat's configurations against kd_knn, scene by scene, from
    results/octree_variants_error/store_error.csv (cornell_bunnies) and its SCENE/ folders (the
    same config with --set scene=...): relMSE with its 95% interval in the band within one kernel
    radius of edges and contacts (bin r0_1) and in the interior beyond three radii (r3_), and
    whether its mean is no worse than kd_knn's in both, interval by interval where they separate."""
    base = os.path.join(RES, "octree_variants_error")
    if not os.path.isdir(base):
        return []
    sources = [("cornell_bunnies", "octree_variants_error/store_error.csv")] + [
        (d, f"octree_variants_error/{d}/store_error.csv") for d in sorted(os.listdir(base))
        if os.path.isfile(os.path.join(base, d, "store_error.csv"))]
    lines = ["", "## octree_splat's variants against kd_knn, store error by scene", "",
             "`build/run_experiment experiments/configs/octree_variants_error.toml` (and `--set scene=../scenes/NAME.toml "
             "--out results/octree_variants_error/NAME`): relMSE at the scene's recorded gather hits over photon seeds, "
             "mean +- 95% interval. Band: within one kernel radius of edges and contacts; interior: beyond three. "
             "Verdict: the configuration's mean against kd_knn's in each bin ('<=' no worse; 'worse'), '(resolved)' where "
             "the two intervals separate.", "",
             "| scene | configuration | seeds | band relMSE | interior relMSE | against kd_knn | commit |", "|---|---|---|---|---|---|---|"]
    for scene, rel in sources:
        se = rows(rel)
        if not se:
            continue
        bins = {}
        for r in se:
            bins.setdefault((r["store"], r["params"]), {})[r["bin"]] = r
        kd = next((v for (store, _), v in bins.items() if store == "kd_knn"), None)

        for (store, params), b in bins.items():
            band, inner = b.get("r0_1"), b.get("r3_")
            verdict = "-" if store == "kd_knn" or kd is None else \
                f"band {against_kd_knn(band, kd.get('r0_1'))}, interior {against_kd_knn(inner, kd.get('r3_'))}"
            first = b.get("all") or band or {}
            lines.append(f"| {scene} | {store} {params} | {first.get('seeds', '?')} | {term(band, 'relmse')} | {term(inner, 'relmse')} | {verdict} | "
                         f"{first.get('commit', '?')} |")
    return lines


def main():
    out = []
    stamp = set()

    def add(claim, paper, ours, ratio, source):
        out.append(f"| {claim} | {paper} | {ours} | {ratio} | {source} |")

    def missing(claim, paper, source):
        if source in INCOMPLETE:
            add(claim, paper, "incomplete sweep (runs.incomplete)", "-", f"{source} (rerun it)")
        else:
            add(claim, paper, "not run", "-", f"{source} (scripts/reproduce --all)")

    fig = rows("figure1/runs.csv")
    if fig:
        first_kd = lambda rs: next((r for r in rs if r["store"] == "kd_precomputed"), None)  # noqa: E731
        def octree_with(index):
            return lambda rs: next((r for r in rs if r["store"] == "octree_splat" and (r.get("param_index") or "octree") == index), None)

        first_oc = octree_with("octree")  # the paper's index
        kd, oc = first_kd(fig), first_oc(fig)
        for r in fig:
            stamp.add((r["commit"], r["machine"], r["threads"]))
        if kd and oc:
            # With rounds (kd, octree, kd, octree, ... in one process) the ratio of each round, and
            # the median round's; times are medians over the rounds.
            def over_rounds(store_of, value):
                return median([value(x) for x in (store_of(rs) for rs in by_round(fig)) if x is not None])

            def ratio_text(values):
                if len(values) == 1:
                    return f"{values[0]:.2f}x"
                return f"{median(values):.2f}x (median of {len(values)} rounds; {min(values):.2f}-{max(values):.2f})"

            # The paper times trace and splat (59.5 s) and gives voxelizing apart (3.5 s): its 3.07x
            # compares like with like only with the voxelization apart, so that row does; the next
            # row counts the voxelization in, against the paper's figures summed the same way.
            pk, po = over_rounds(first_kd, photon_phase_paper), over_rounds(first_oc, photon_phase_paper)
            add("Figure 1 photon phase, kd-tree (trace, balance, precompute 1/4) vs octree (trace, splat; "
                "voxelizing timed apart, as the paper's)", "182.7 s vs 59.5 s (3.07x)", f"{pk:.2f} s vs {po:.2f} s",
                ratio_text(round_ratios(fig, first_kd, first_oc, photon_phase_paper)), "figure1/runs.csv")
            pa = over_rounds(first_oc, photon_phase)
            add("Figure 1 photon phase with the octree's voxelizing counted in", "182.7 s vs 59.5 + 3.5 s (2.90x)",
                f"{pk:.2f} s vs {pa:.2f} s", ratio_text(round_ratios(fig, first_kd, first_oc, photon_phase)),
                "figure1/runs.csv")
            render = lambda r: float(r["render_s"])  # noqa: E731
            rk, ro = over_rounds(first_kd, render), over_rounds(first_oc, render)
            add("Figure 1 direct visualization time", "5.2 s vs 1.54 s (3.4x)", f"{rk:.3f} s vs {ro:.3f} s",
                ratio_text(round_ratios(fig, first_kd, first_oc, render)), "figure1/runs.csv")
            packed = octree_with("packed")
            if packed(fig):
                pp, rp = over_rounds(packed, photon_phase_paper), over_rounds(packed, render)
                add("Figure 1 photon phase, kd-tree vs octree with the packed index (not the paper's; voxelizing apart)",
                    "-", f"{pk:.2f} s vs {pp:.2f} s", ratio_text(round_ratios(fig, first_kd, packed, photon_phase_paper)),
                    "figure1/runs.csv")
                add("Figure 1 photon phase, kd-tree vs octree with the packed index, voxelizing counted in", "-",
                    f"{pk:.2f} s vs {over_rounds(packed, photon_phase):.2f} s",
                    ratio_text(round_ratios(fig, first_kd, packed, photon_phase)), "figure1/runs.csv")
                add("Figure 1 direct visualization time, kd-tree vs octree with the packed index", "-",
                    f"{rk:.3f} s vs {rp:.3f} s", ratio_text(round_ratios(fig, first_kd, packed, render)), "figure1/runs.csv")
            query = lambda r: float(r["ns_per_query"])  # noqa: E731
            qk, qo = over_rounds(first_kd, query), over_rounds(first_oc, query)
            add("Query inside the visualization, kd 1-NN precomputed vs octree", "> 10x", f"{qk:.0f} ns vs {qo:.0f} ns",
                f"{qk / qo:.1f}x", "figure1/runs.csv")
            add("Figure 1 image error (relMSE vs path-traced reference)", "not given",
                f"kd {f(float(kd['relmse'] or 'nan'))}, octree {f(float(oc['relmse'] or 'nan'))}", "-", "figure1/runs.csv")
            add("Photons stored per emitted (paper: 3M from 500k)", "6.0", f"{int(kd['photons_stored']) / int(kd['photons_emitted']):.2f}",
                "-", "figure1/runs.csv")
    else:
        missing("Figure 1 photon phase and visualization", "182.7 s vs 59.5 s; 5.2 s vs 1.54 s", "figure1/runs.csv")

    # The thesis: gather rays are fast, so the query must be too. Rays from bench/tracers.csv, the
    # query at recorded gather hits from bench/stores.csv (both on cornell_bunnies, 1 thread).
    tr = rows("bench/tracers.csv")
    bench = rows("bench/stores.csv")
    if tr:
        rate = {(r["tracer"], r["ray_kind"], r["threads"]): float(r["mrays_per_s"]) for r in tr}
        w, m, e = (rate.get((t, "gather", "1")) for t in ("kd_wald", "kd_mt", "embree"))
        if w and e:
            add("Gather rays per second, SAH kd-tree + Wald's test, 1 thread (Embree beside it)", "about 1M rays/s (2006)",
                f"{w:.2f} M/s (Embree {e:.2f} M/s)", f"{w / e:.2f}x Embree", "bench/tracers.csv")
        if w and m:
            pw, pm = rate.get(("kd_wald", "primary", "1")), rate.get(("kd_mt", "primary", "1"))
            add("Whole traversal, kd_wald vs kd_mt (same tree, triangle packets), gather / primary rays", "-",
                f"{w:.2f} vs {m:.2f} / {pw:.2f} vs {pm:.2f} M/s", f"{w / m:.3f}x / {pw / pm:.3f}x", "bench/tracers.csv")
        wt, mt = rate.get(("wald_test", "triangle_test", "1")), rate.get(("mt_test", "triangle_test", "1"))
        if wt and mt:
            add("Triangle test, Wald's projection vs Moller-Trumbore (scalar, the scene's own tested pairs)", "2x",
                f"{wt:.1f} vs {mt:.1f} M tests/s", f"{wt / mt:.2f}x", "bench/tracers.csv")
        pre = next((r for r in bench or [] if r["store"] == "kd_precomputed"), None)
        oct9 = next((r for r in bench or [] if r["store"] == "octree_splat" and r["engine"] == "depth9"), None)
        if w and pre and oct9:
            ray_ns = 1e3 / w
            for r, paper in ((pre, "~3x slower than the ray"), (oct9, "not stated (10x faster than the kd lookup)")):
                q = float(r["ns_per_query"])
                add(f"Irradiance query vs tracing the gather ray, {r['store']} {r['engine']}, 1 thread", paper,
                    f"{q:.0f} ns vs {ray_ns:.0f} ns per ray", f"{q / ray_ns:.2f}x", "bench/stores.csv, bench/tracers.csv")
    else:
        missing("Gather ray speed and Wald vs Moller-Trumbore", "about 1M rays/s; 2x", "bench/tracers.csv")

    if bench:
        pre = next((r for r in bench if r["store"] == "kd_precomputed"), None)
        for r in bench:
            if r["store"] == "octree_splat" and pre:
                for col, label in (("ns_per_query", "each store's faster path"), ("ns_per_query_single", "single"),
                                   ("ns_per_query_batched", "batched (both stores batched)")):
                    a, b = float(pre[col]), float(r[col])
                    add(f"Query at recorded gather hits, kd_precomputed vs octree_splat {r['engine']}, {label}, 1 thread",
                        "> 10x", f"{a:.0f} ns vs {b:.0f} ns", f"{a / b:.1f}x{per_round_speedup(r, col)}", "bench/stores.csv")
                pk, po, pv = photon_phase_paper(pre), photon_phase_paper(r), photon_phase(r)
                add(f"Photon phase on ~3M stored photons, 1 thread, octree {r['engine']} (voxelizing apart; "
                    f"counted in: {pv:.2f} s, {pk / pv:.2f}x)", "3.07x", f"{pk:.2f} s vs {po:.2f} s", f"{pk / po:.2f}x",
                    "bench/stores.csv")
        floor = against_floor(bench)
        if floor:
            add("Query at recorded gather hits against the memory floor (one random cold line read per point, the same "
                "rounds), single / batched, 1 thread", "not stated", *floor, "bench/stores.csv")
    else:
        missing("Query speed at recorded gather hits", "> 10x", "bench/stores.csv")

    vox = rows("bench/voxelize.csv")
    if vox:
        for r in vox:
            add(f"Voxelize {int(r['triangles']):,} triangles at depth {r['depth']}, {r['threads']} threads", "3.5 s (2006)",
                f"{float(r['voxelize_s']):.3f} s, {int(r['voxels']):,} voxels", faster_or_slower(3.5, float(r["voxelize_s"])),
                "bench/voxelize.csv")

    fg = rows("final_gather/runs.csv")
    if fg:
        by = {r["store"]: r for r in fg}
        if "kd_precomputed" in by and "octree_splat" in by:
            a, b = float(by["kd_precomputed"]["render_s"]), float(by["octree_splat"]["render_s"])
            add("Final gather time at equal gather rays, kd_precomputed vs octree_splat", "about 3x",
                f"{a:.2f} s vs {b:.2f} s (relMSE {f(float(by['kd_precomputed']['relmse']))} vs {f(float(by['octree_splat']['relmse']))})",
                f"{a / b:.2f}x", "final_gather/runs.csv")
    else:
        missing("Final gather speedup", "about 3x", "final_gather/runs.csv")

    ds = rows("depth_sweep/runs.csv")
    if ds:
        pts = depth_sweep_points(ds)
        for (d0, s0, _, _), (d1, s1, _, _) in zip(pts, pts[1:]):
            add(f"Splat rate, depth {d0} -> {d1}", "halves (0.5x)", f"{s0 / 1e6:.2f} -> {s1 / 1e6:.2f} M photons/s",
                f"{s1 / s0:.2f}x", "depth_sweep/runs.csv")
        for d, _, v, q in pts:
            add(f"Voxelize the scene at depth {d} ({ds[0]['scene']}, ~209k triangles)", "3.5 s (2006, depth not given)",
                f"{v:.2f} s", "-", "depth_sweep/runs.csv")
    else:
        missing("Splat rate per extra depth level; voxelization time", "halves; 3.5 s", "depth_sweep/runs.csv")

    for experiment in ("speed_vs_error", "speed_vs_error_samples", "speed_vs_error_floor"):
        speed_vs_error_rows(experiment, add, missing)

    se = rows("hard_cases/store_error.csv")
    if se:
        # Store error where the final gather queries the store, over photon seeds, split into
        # bias^2 and variance per distance bin (experiments/lib/store_error_seeds.h): the paper's
        # "boundary bias is harder to fight" as measured. Intervals: 95% over points.
        groups = {}
        for r in se:
            groups.setdefault((r["store"], r["params"], r["photons_emitted"]), {})[r["bin"]] = r
        for (store, params, emitted), bins in groups.items():
            parts = []
            for b, label in (("all", "all"), ("r0_1", "< 1 radius"), ("r1_3", "1-3 radii"), ("r3_", "> 3 radii")):
                r = bins.get(b)
                if r is None or not r.get("relmse"):
                    parts.append(f"{label}: no points")
                    continue
                parts.append(f"{label} ({r['points']} pts): bias {term(r, 'bias', True)}, bias^2 {term(r, 'bias2')}, "
                             f"variance {term(r, 'variance')}")
            a = bins.get("all", {})
            add(f"Store error at {a.get('points', '?')} {a.get('points_at', '')} points by distance to edges/contacts "
                f"in kernel radii, {store} {params}, {int(emitted):,} photons, {a.get('seeds', '?')} photon seeds, "
                f"reference noise {term(a, 'reference_noise')}, {a.get('unreachable', '?')} unreachable (leak {a.get('leak', '-')})",
                "boundary bias harder to fight for the octree", "; ".join(parts), "-", "hard_cases/store_error.csv")
        # kd_precomputed's bias against its fraction and where its estimates come from
        # (tests/kd_precomputed_bias_test.cpp): all = Christensen (the point's own photon at the
        # kernel's peak, +3/(k-2), against the nearest-point choice favouring sparse points),
        # all_but_self = the choice alone, unselected = neither.
        pre = sorted(((r.get("param_estimate_from") or "all", float(r["param_fraction"]), float(r["bias"]),
                       float(r["bias_ci95"] or 0)) for r in se
                      if r["store"] == "kd_precomputed" and r["bin"] == "all" and r.get("bias") and r.get("param_fraction")))
        if len(pre) > 1:
            add("kd_precomputed mean bias (all points, 95% interval) by estimate_from and fraction",
                "-", "; ".join(f"{src} {fr:g}: {b:+.4f} +- {h:.4f}" for src, fr, b, h in pre), "-",
                "hard_cases/store_error.csv")
        # The paper's boundary claim in one row: bias^2 within one kernel radius of other geometry,
        # each store's default configuration (the first of its rows), octree_splat against kd_knn.
        near = []
        for (store, params, emitted), bins in groups.items():
            r = bins.get("r0_1")
            if r and r.get("bias2"):
                near.append((store, params, float(r["bias2"]), float(r["bias2_ci95"] or "inf"), r["points"]))
        first = {}
        for row in near:
            first.setdefault(row[0], row)
        if "octree_splat" in first and "kd_knn" in first:
            (_, kp, kb, kh, _) = first["kd_knn"]
            verdicts = []
            for store, params, ob, oh, _ in near:
                if store != "octree_splat":
                    continue
                v = compare_intervals((ob - oh, ob + oh), (kb - kh, kb + kh))
                verdicts.append(f"{params}: " + ("octree smaller" if v == "a faster" else
                                                 "octree larger" if v == "b faster" else "not resolved"))
            add("Boundary bias^2 within one kernel radius of edges/contacts (95% intervals)",
                "boundary bias harder to fight for the octree",
                "; ".join(f"{s} {p} ({n} pts): {f(b)} +- {f(h, 2)}" for s, p, b, h, n in near),
                f"octree_splat vs kd_knn {kp}: " + "; ".join(verdicts), "hard_cases/store_error.csv")
    else:
        missing("Store error by distance to edges, over photon seeds", "boundary bias harder to fight for the octree",
                "hard_cases/store_error.csv")

    # Direct visualization on Figure 1's setup, octree_splat's lookups (the paper's nearest voxel
    # against the filtered one, with the crease-safe splat and the adaptive filter), over seeds.
    look = rows("octree_lookup/runs.csv")
    if look:
        by = {}
        for r in look:
            by.setdefault((r["store"], r["params"]), []).append(r)
        for (store, params), rs in by.items():
            rel = [float(r["relmse"]) for r in rs]
            m, h = mean_ci(rel)
            black = [int(r["black_pixels"]) for r in rs if r.get("black_pixels")]
            add(f"Direct visualization, {store} {params}, {len(rs)} seeds (Figure 1's setup)",
                "black specks, voxel blocks, crease strip (Figure 1)" if store == "octree_splat" else "-",
                f"relMSE {f(m, 4)} +- {f(h, 2)}, black pixels where the reference is lit: {black}, "
                f"visualization {min(float(r['render_s']) for r in rs):.3f} s", "-", "octree_lookup/runs.csv")
    else:
        missing("Direct visualization with octree_splat's lookups", "black specks (Figure 1)", "octree_lookup/runs.csv")

    mem = rows("memory_scaling/runs.csv")
    if mem:
        for store in sorted({r["store"] for r in mem}):
            pts = sorted((int(r["photons_emitted"]), int(r["memory_bytes"])) for r in mem if r["store"] == store)
            if len(pts) > 1:
                add(f"Memory {store}, {pts[0][0]:,} -> {pts[-1][0]:,} photons emitted",
                    "octree bounded by voxels; kd grows with photons",
                    f"{pts[0][1] / 2**20:.1f} -> {pts[-1][1] / 2**20:.1f} MiB", f"{pts[-1][1] / pts[0][1]:.1f}x",
                    "memory_scaling/runs.csv")
    else:
        missing("Memory growth with photons", "octree bounded, kd grows", "memory_scaling/runs.csv")

    text = ["# The paper's claims, side by side", "",
            "Every figure below is computed by `scripts/tables.py` from the CSVs it names; none is typed in.",
            "Paper: Vostryakov 2006, Athlon XP 2500+. Ours: " +
            "; ".join(f"commit {c}, {m}, {t} threads" for c, m, t in sorted(stamp)) + ".", "",
            "| claim | paper | ours | ratio | source |", "|---|---|---|---|---|"] + out + scene_table() + variants_table() + [""]
    path = os.path.join(RES, "TABLES.md")
    with open(path + ".tmp", "w") as fh:
        fh.write("\n".join(text))
    os.replace(path + ".tmp", path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
