#!/usr/bin/python3
"""Plot any results folders' CSV columns against each other (ann-benchmarks' plotter is the model).

  scripts/plot.py RESULTS_DIR... --x EXPR --y EXPR [--y EXPR ...] [--hue COLUMN] [--log | --logx | --logy]
                  [--pareto] [--aggregate none|mean|min|max] [--csv runs.csv] [--title TEXT] --out FILE.png

EXPR is a column of the CSV (relmse, render_s, param_depth, ...), a key of its `detail` column
(splat_s, voxels, ...), a number, or arithmetic of them: "trace_s+build_s+render_s",
"photons_stored/splat_s", "1e3/ns_per_query". Points sharing (hue, x) are aggregated (default mean,
with 95% t intervals as error bars when there are several); --pareto draws the lower-left front
over all points (faster and more accurate is better). Rows of --quick runs are left out, and a
folder whose sweep did not finish (runs.incomplete) is refused. Folders are labelled by name when
there are several. The project's own plots (scripts/reproduce --all) are three invocations:

  plot.py results/speed_vs_error --x relmse --y trace_s+build_s+render_s --hue store --log --pareto --aggregate none \\
      --title "speed vs error" --out results/speed_vs_error.png
  plot.py results/depth_sweep --x param_depth --y photons_stored/splat_s --y 1e9/ns_per_query --aggregate max --logy \\
      --title "octree_splat: splat rate (photons/s) and query rate (queries/s)" --out results/depth_sweep.png
  plot.py results/memory_scaling --x photons_emitted --y memory_bytes/1048576 --hue store --log \\
      --title "store memory (MiB) against photons emitted" --out results/memory_scaling.png
"""
import argparse
import math
import os
import re
import sys

from octgi_results import key_values, mean_ci, pareto_front, read_rows

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def details(row):
    return key_values(row.get("detail"))


def evaluate(expr, row):
    """The value of expr on row, or None where a named value is empty or not a number."""
    d = details(row)
    names = {}
    for name in set(NAME.findall(expr)):
        if re.fullmatch(r"e\d*", name):  # the exponent of a literal such as 1e9
            continue
        text = row[name] if name in row else d.get(name)
        try:
            names[name] = float(text)
        except (TypeError, ValueError):
            return None
    try:
        value = eval(compile(expr, "<expr>", "eval"), {"__builtins__": {}}, names)  # names and arithmetic only
    except ZeroDivisionError:
        return None
    return value if math.isfinite(value) else None


def check_expr(expr, columns, detail_keys):
    if not re.fullmatch(r"[A-Za-z0-9_.+\-*/() ]+", expr):
        return f"'{expr}': only column names, numbers and + - * / ( ) are allowed"
    unknown = [n for n in NAME.findall(expr) if not re.fullmatch(r"e\d*", n) and n not in columns and n not in detail_keys]
    if unknown:
        return f"'{expr}': no column or detail key {', '.join(unknown)} (columns: {', '.join(columns)})"
    return None


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", metavar="RESULTS_DIR")
    ap.add_argument("--x", required=True)
    ap.add_argument("--y", required=True, action="append")
    ap.add_argument("--hue", default=None, help="column whose values get a series each (default: none)")
    ap.add_argument("--log", action="store_true", help="both axes logarithmic")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--pareto", action="store_true", help="mark the lower-left Pareto front over all points")
    ap.add_argument("--aggregate", choices=("none", "mean", "min", "max"), default="mean")
    ap.add_argument("--csv", default="runs.csv", help="the CSV in each folder (runs.csv, store_error.csv)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    series = {}
    for folder in a.dirs:
        path = os.path.join(folder, a.csv)
        data = read_rows(path)
        if data is None:
            print(f"plot.py: {path}: missing or from an unfinished sweep", file=sys.stderr)
            return 2
        if not data:
            print(f"plot.py: {path}: no result rows", file=sys.stderr)
            return 2
        columns = list(data[0].keys())
        detail_keys = set().union(*(details(r).keys() for r in data))
        for expr in [a.x] + a.y:
            err = check_expr(expr, columns, detail_keys)
            if err:
                print(f"plot.py: {path}: {err}", file=sys.stderr)
                return 2
        if a.hue and a.hue not in columns:
            print(f"plot.py: {path}: no column '{a.hue}' for --hue", file=sys.stderr)
            return 2
        for r in data:
            x = evaluate(a.x, r)
            for y_expr in a.y:
                y = evaluate(y_expr, r)
                if x is None or y is None:
                    continue
                label = " ".join(filter(None, [os.path.basename(os.path.normpath(folder)) if len(a.dirs) > 1 else "",
                                              r[a.hue] if a.hue else "", y_expr if len(a.y) > 1 else ""]))
                series.setdefault(label or y_expr, {}).setdefault(x, []).append(y)
    if not series:
        print("plot.py: no row has both values", file=sys.stderr)
        return 2
    fig, ax = plt.subplots(figsize=(7, 5))
    everything = []
    for label in sorted(series):
        xs = sorted(series[label])
        if a.aggregate == "none":
            pts = [(x, y) for x in xs for y in series[label][x]]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", alpha=0.8, label=f"{label} ({len(pts)} points)")
        else:
            pts, err = [], []
            for x in xs:
                ys = series[label][x]
                if a.aggregate == "mean":
                    m, h = mean_ci(ys)
                    pts.append((x, m))
                    err.append(h if len(ys) > 1 and math.isfinite(h) else 0.0)
                else:
                    pts.append((x, min(ys) if a.aggregate == "min" else max(ys)))
                    err.append(0.0)
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=err if any(err) else None, fmt="o-", capsize=3,
                        label=label)
        everything += pts
    if a.pareto:
        front = pareto_front(sorted(everything))
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=2, label="Pareto front")
    if a.log or a.logx:
        ax.set_xscale("log")
    if a.log or a.logy:
        ax.set_yscale("log")
    ax.set_xlabel(a.x)
    ax.set_ylabel(", ".join(a.y))
    ax.set_title(a.title or f"{', '.join(a.y)} against {a.x}", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out + ".tmp.png", dpi=130)
    os.replace(a.out + ".tmp.png", a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
