#!/usr/bin/python3
"""Plots from results/*/runs.csv: speed_vs_error.png (log-log time against relMSE, one curve per
store, Pareto front marked), depth_sweep.png (splat and query rate against depth),
memory_scaling.png (store memory against photons emitted). Reads CSV only."""
import os
import sys

from octgi_results import depth_sweep_points, read_rows

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "results")


def rows(name):
    path = os.path.join(RES, name, "runs.csv")
    return read_rows(path)  # None if missing or unfinished (runs.incomplete): never a partial sweep as a result


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=130)
    os.replace(path + ".tmp.png", path)
    print(f"wrote {path}")


def speed_vs_error():
    data = rows("speed_vs_error")
    if not data:
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    points = []
    for store in sorted({r["store"] for r in data}):
        pts = sorted((float(r["relmse"]), float(r["trace_s"]) + float(r["build_s"]) + float(r["render_s"]), r["params"],
                      r["photons_emitted"]) for r in data if r["store"] == store and r["relmse"])
        points += [(e, t, store) for e, t, _, _ in pts]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", label=f"{store} ({len(pts)} runs)", alpha=0.8)
    front, best = [], float("inf")
    for e, t, s in sorted(points):
        if t < best:
            front.append((e, t))
            best = t
    ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=2, label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("relMSE against the path-traced reference")
    ax.set_ylabel("photon phase + final gather, s")
    ax.set_title(f"speed vs error, {data[0]['scene']}, {data[0]['width']}x{data[0]['height']}, {data[0]['gather_rays']} gather rays")
    ax.legend(fontsize=8)
    save(fig, os.path.join(RES, "speed_vs_error.png"))


def depth_sweep():
    data = rows("depth_sweep")
    if not data:
        return
    pts = [(d, rate, ns) for d, rate, _, ns in depth_sweep_points(data)]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], "o-", label="splat rate, M photons/s")
    ax.plot([p[0] for p in pts], [1e3 / p[2] for p in pts], "s-", label="query rate, M queries/s")
    ax.set_yscale("log")
    ax.set_xlabel("octree depth")
    ax.legend()
    ax.set_title(f"octree_splat rates against depth ({data[0]['threads']} thread(s))")
    save(fig, os.path.join(RES, "depth_sweep.png"))


def memory_scaling():
    data = rows("memory_scaling")
    if not data:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for store in sorted({r["store"] for r in data}):
        pts = sorted((int(r["photons_emitted"]), int(r["memory_bytes"])) for r in data if r["store"] == store)
        ax.plot([p[0] for p in pts], [p[1] / 2**20 for p in pts], "o-", label=store)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("photons emitted")
    ax.set_ylabel("store memory, MiB")
    ax.legend()
    save(fig, os.path.join(RES, "memory_scaling.png"))


if __name__ == "__main__":
    speed_vs_error()
    depth_sweep()
    memory_scaling()
    sys.exit(0)
