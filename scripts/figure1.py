#!/usr/bin/python3
"""Compose the paper's Figure 1 from results/figure1/runs.csv: the two direct visualizations
side by side, each captioned with its photon phase and visualization times (and its error)."""
import os
import sys

from octgi_results import read_rows

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    run_dir = os.path.join(ROOT, "results", "figure1")
    path = os.path.join(run_dir, "runs.csv")
    rows = read_rows(path)  # None if missing or unfinished (runs.incomplete)
    if rows is None:
        print(f"figure1.py: {path} missing or incomplete; run build/run_experiment experiments/configs/figure1.toml",
              file=sys.stderr)
        return 1
    wanted = [r for r in rows if r["store"] in ("kd_precomputed", "octree_splat")]
    if len(wanted) < 2:
        print("figure1.py: runs.csv needs a kd_precomputed and an octree_splat row", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(1, len(wanted), figsize=(6 * len(wanted), 6.9), dpi=150)
    titles = {"kd_precomputed": "kd-tree: trace, balance, precompute at 1/4", "octree_splat": "octree texture: trace and splat"}
    for ax, r in zip(axes, wanted):
        ax.imshow(mpimg.imread(os.path.join(run_dir, r["image"])))
        ax.set_axis_off()
        phase = float(r["trace_s"]) + float(r["build_s"])
        caption = (f"{titles[r['store']]}\nphoton phase {phase:.2f} s (trace {float(r['trace_s']):.2f} + build "
                   f"{float(r['build_s']):.2f}), visualization {float(r['render_s']):.2f} s\n"
                   f"{int(r['photons_emitted']):,} emitted, {int(r['photons_stored']):,} stored, "
                   f"relMSE {float(r['relmse'] or 'nan'):.4f}")
        ax.set_title(caption, fontsize=8)
    fig.suptitle(f"Figure 1 ({wanted[0]['width']}x{wanted[0]['height']}, {wanted[0]['scene']}, commit {wanted[0]['commit']}, "
                 f"{wanted[0]['machine']}, {wanted[0]['threads']} threads)", fontsize=9)
    fig.tight_layout()
    out = os.path.join(run_dir, "figure1.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
