#!/usr/bin/python3
"""Compose the paper's Figure 1 from results/figure1/runs.csv: the two direct visualizations
side by side, each captioned with its photon phase and visualization times (and its error)."""
import os
import sys

from octgi_results import by_round, detail, median, photon_phase, photon_phase_paper, read_rows, round_ratios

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
    rows = [r for r in rows if r["store"] in ("kd_precomputed", "octree_splat")]
    rounds = by_round(rows)
    wanted = rounds[0] if rounds else []  # the images are the same in every round
    if len(wanted) < 2:
        print("figure1.py: runs.csv needs a kd_precomputed and an octree_splat row", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(1, len(wanted), figsize=(6 * len(wanted), 6.9), dpi=150)
    titles = {"kd_precomputed": "kd-tree: trace, balance, precompute at 1/4", "octree_splat": "octree texture: trace and splat"}
    def title(r):
        if r["store"] == "octree_splat" and (r.get("param_index") or "octree") != "octree":
            return f"octree texture, {r['param_index']} index (not the paper's): trace and splat"
        return titles[r["store"]]

    for i, (ax, r) in enumerate(zip(axes, wanted)):
        ax.imshow(mpimg.imread(os.path.join(run_dir, r["image"])))
        ax.set_axis_off()
        same = [rs[i] for rs in rounds if i < len(rs)]  # this run in every round
        # The paper's photon phase (voxelizing apart, as it gives its 3.5 s apart), then the
        # voxelizing itself.
        voxelize = median([detail(x, "voxelize_s") or 0.0 for x in same])
        caption = (f"{title(r)}\nphoton phase {median([photon_phase_paper(x) for x in same]):.2f} s (trace "
                   f"{median([float(x['trace_s']) for x in same]):.2f} + build "
                   f"{median([photon_phase_paper(x) - float(x['trace_s']) for x in same]):.2f})"
                   f"{f'; voxelizing {voxelize:.2f} s apart' if voxelize > 0 else ''}\n"
                   f"visualization {median([float(x['render_s']) for x in same]):.3f} s"
                   f"{f' (medians of {len(same)} rounds)' if len(same) > 1 else ''}\n"
                   f"{int(r['photons_emitted']):,} emitted, {int(r['photons_stored']):,} stored, "
                   f"relMSE {float(r['relmse'] or 'nan'):.4f}")
        ax.set_title(caption, fontsize=8)
    kd = lambda rs: next((x for x in rs if x["store"] == "kd_precomputed"), None)  # noqa: E731
    spread = ""
    for i, r in enumerate(wanted):
        if r["store"] != "octree_splat":
            continue
        octree = lambda rs, i=i: rs[i] if i < len(rs) else None  # noqa: E731
        photon = round_ratios(rows, kd, octree, photon_phase_paper)
        whole = round_ratios(rows, kd, octree, photon_phase)
        visual = round_ratios(rows, kd, octree, lambda x: float(x["render_s"]))
        if len(photon) > 1:
            spread += (f"\nkd / octree ({r.get('param_index') or 'octree'} index) per round: photon phase "
                       f"{', '.join(f'{x:.2f}' for x in photon)} (median {median(photon):.2f}; voxelizing counted in: "
                       f"median {median(whole):.2f}), visualization "
                       f"{', '.join(f'{x:.2f}' for x in visual)} (median {median(visual):.2f})")
    fig.suptitle(f"Figure 1 ({wanted[0]['width']}x{wanted[0]['height']}, {wanted[0]['scene']}, commit {wanted[0]['commit']}, "
                 f"{wanted[0]['machine']}, {wanted[0]['threads']} threads){spread}", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.035 * spread.count("\n")))  # room for the per-round lines
    out = os.path.join(run_dir, "figure1.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
