"""Helpers shared by tables.py and plot.py for reading results/*/runs.csv rows."""


def detail(row, key):
    """A float from a row's `detail` column (key=value;key=value), or None."""
    for part in (row.get("detail") or "").split(";"):
        if part.startswith(key + "="):
            return float(part.split("=", 1)[1])
    return None


def param(row, name):
    """A store parameter of a row as a number: its param_<name> column (every parameter has one,
    defaults included). Rows written before those columns existed carry only the packed
    `params` text, which is parsed as k=v;k=v."""
    text = row.get("param_" + name)
    if text is None:
        packed = dict(p.split("=", 1) for p in (row.get("params") or "").split(";") if "=" in p)
        text = packed.get(name)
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
