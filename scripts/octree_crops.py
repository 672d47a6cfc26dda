#!/usr/bin/python3
"""Crops of octree_splat's direct visualizations, side by side with the reference's, from
results/octree_lookup/runs.csv (experiments/configs/octree_lookup.toml): the paper's
nearest-voxel lookup against the filtered lookup, and the crease-safe splat with it. Default box:
the tall block's top front edge on cornell_bunnies' camera (where the top face's photons leaked
onto the front face, and the voxel blocks show); --box X0 Y0 X1 Y1 as fractions of the image.
Each panel is captioned with its run's relMSE and black_pixels (black where the reference is lit).
  scripts/octree_crops.py [--seed N] [--box X0 Y0 X1 Y1] [--out FILE]"""
import argparse
import os
import sys

from octgi_results import key_values, read_rows

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def label(r):
    p = key_values(r["params"])
    parts = [r["store"]] + [f"{k}={p[k]}" for k in ("depth", "filter", "lookup", "crease") if k in p]
    return " ".join(parts)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=os.path.join(ROOT, "results", "octree_lookup"))
    ap.add_argument("--seed", default="1")
    ap.add_argument("--box", nargs=4, type=float, default=[0.28, 0.24, 0.56, 0.37])
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    rows = read_rows(os.path.join(a.results, "runs.csv"))
    if rows is None:
        print(f"octree_crops.py: {a.results}/runs.csv missing or incomplete", file=sys.stderr)
        return 1
    rows = [r for r in rows if r["seed"] == a.seed and r["image"]]
    if not rows:
        print(f"octree_crops.py: no rows with seed {a.seed} and an image", file=sys.stderr)
        return 1
    ref_path = os.path.join(ROOT, rows[0]["reference"].replace(".exr", ".png"))
    panels = [("reference (path traced, upscaled)", mpimg.imread(ref_path), None)] if os.path.exists(ref_path) else []
    panels += [(label(r), mpimg.imread(os.path.join(a.results, r["image"])), r) for r in rows]
    x0, y0, x1, y1 = a.box
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), dpi=130)
    for ax, (title, img, r) in zip(axes, panels):
        h, w = img.shape[:2]
        ax.imshow(img[int(y0 * h):int(y1 * h), int(x0 * w):int(x1 * w)], interpolation="nearest")
        ax.set_axis_off()
        if r is not None:
            title += f"\nrelMSE {float(r['relmse']):.4f}, black pixels {r.get('black_pixels', '?')} (whole image)"
        ax.set_title(title, fontsize=8)
    fig.suptitle(f"{rows[0]['scene']}, seed {a.seed}, commit {rows[0]['commit']}: crop {a.box}", fontsize=8)
    fig.tight_layout()
    out = a.out or os.path.join(a.results, "edge_crop.png")
    fig.savefig(out + ".tmp.png")
    os.replace(out + ".tmp.png", out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
