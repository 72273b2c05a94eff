"""Shared pieces of the fracture validation scripts (fracture_*.py; issue 4,
Validation): the casing's elements in the initial configuration (layer,
angle, axial position), the unrolled outer surface as polygons, snapshot
access, the time the detonation front enters the cylinder, and the small
CSV and figure helpers. Reads run.h5 and fragments.h5 as docs/formats.md
describes them."""
import csv
import math
import os
import tomllib

import h5py
import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def text(value):
    """A string attribute or dataset value as str (the tools write fixed-length strings: bytes in h5py)."""
    return value.decode() if isinstance(value, bytes) else str(value)


def scene_of(run):
    """The scene recorded in a run (its run record) as a dict."""
    return tomllib.loads(text(run["provenance"].attrs["scene_text"]))


def front_entry_time(scene, casing="casing"):
    """Time at which the detonation front reaches the casing's front end: the
    initiation time plus the charge's run from the initiation point at the
    explosive's detonation velocity (data/materials.toml; docs/validation/targets.md:
    11.1 us for the paper's 8.89 cm). scene: a dict (scene_of(run) for a run)."""
    part = next(p for p in scene["part"] if p["name"] == casing)
    charge = next(p for p in scene["part"] if p["name"] != casing)
    # The axial component of the point: (x, y, z) in 3D, (r, z) in axisymmetry
    # (docs/scene.md, "Vectors"); default on the axis at the charge's z_min.
    axi = scene.get("domain", {}).get("kind") == "axisymmetric"
    point = scene.get("explosive", {}).get("initiation_point")
    z_init = _metres(point[1] if axi else point[2]) if point else _metres(charge["z_min"])
    with open(os.path.join(REPO, "data", "materials.toml"), "rb") as f:
        d = tomllib.load(f)[charge["material"]]["detonation_velocity"]
    t0 = _seconds(scene.get("solver", {}).get("initiation_time", "0 s"))
    return t0 + (_metres(part["z_min"]) - z_init) / d


def _metres(v):
    if isinstance(v, (int, float)):
        return float(v)
    x, unit = v.split()
    return float(x) * {"m": 1.0, "cm": 1e-2, "mm": 1e-3}[unit]


def _seconds(v):
    if isinstance(v, (int, float)):
        return float(v)
    x, unit = v.split()
    return float(x) * {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]


class Casing:
    """The casing's elements of a run's /mesh in the initial configuration:
    index (row of /mesh/elements), centroid radius, angle (deg), z (m), mass,
    and for the outermost layer (elements with a face on the outer_surface
    node set) the unrolled face as a polygon in (angle deg, z mm)."""

    def __init__(self, run, part="casing"):
        m = run["mesh"]
        names = [n.decode() if isinstance(n, bytes) else n for n in m["parts/name"][()]]
        ip = names.index(part)
        self.geometry = m["parts/geometry"][ip]  # inner, outer radius, z_min, z_max
        x = m["nodes/position"][()]
        conn = m["elements/connectivity"][()]
        self.index = np.nonzero(m["elements/part"][()] == ip)[0]
        c = conn[self.index]
        cen = x[c].mean(axis=1)
        self.radius = np.hypot(cen[:, 0], cen[:, 1])
        self.angle = np.degrees(np.arctan2(cen[:, 1], cen[:, 0]))
        self.z = cen[:, 2]
        self.mass = m["elements/mass"][()][self.index]
        on_outer = np.zeros(len(x), bool)
        on_outer[m["nodesets/outer_surface/nodes"][()]] = True
        self.outer = on_outer[c].sum(axis=1) >= 4
        self.polygons = []
        for row in np.nonzero(self.outer)[0]:
            nodes = [n for n in c[row] if on_outer[n]]
            p = x[nodes]
            a = np.degrees(np.arctan2(p[:, 1], p[:, 0]))
            zz = p[:, 2] * 1e3
            order = np.argsort(np.arctan2(zz - zz.mean(), a - a.mean()))
            self.polygons.append(np.column_stack([a[order], zz[order]]))

    def in_window(self, z_lo, z_hi):
        return (self.z >= z_lo) & (self.z <= z_hi)


def snapshots(run):
    """[(time s, group)] in order."""
    g = run["snapshots"]
    keys = sorted(k for k in g.keys())
    return [(float(g[k].attrs["time"]), g[k]) for k in keys]


def snapshot_near(run, t):
    """The snapshot nearest time t (s)."""
    return min(snapshots(run), key=lambda s: abs(s[0] - t))


def write_csv(path, header_rows, columns, rows):
    """A small CSV: comment rows (# ...), the column names, the rows."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        for h in header_rows:
            w.writerow(["# " + h[0]] + list(h[1:]))
        w.writerow(columns)
        w.writerows(rows)


def command_of(run):
    return text(run["provenance"].attrs["command_line"])


def draw_unrolled(ax, casing, values, cmap, vmin, vmax, title, mask_colour=None, mask=None):
    """Colours the outer-layer elements of the casing, unrolled as z (mm)
    against angle (deg); values are per outer-layer element (casing.outer
    order); where mask holds, the element is drawn in mask_colour instead."""
    from matplotlib.collections import PolyCollection

    pc = PolyCollection(casing.polygons, array=np.asarray(values, float), cmap=cmap,
                        edgecolors="none", antialiaseds=False)
    pc.set_clim(vmin, vmax)
    ax.add_collection(pc)
    if mask is not None and np.any(mask):
        polys = [p for p, k in zip(casing.polygons, mask) if k]
        ax.add_collection(PolyCollection(polys, facecolors=mask_colour, edgecolors="none",
                                         antialiaseds=False))
    allp = np.concatenate(casing.polygons)
    ax.set_xlim(allp[:, 0].min(), allp[:, 0].max())
    ax.set_ylim(allp[:, 1].min(), allp[:, 1].max())
    ax.set_xlabel("angle [deg]")
    ax.set_title(title, fontsize=9)
    return pc


def percent_change(a, b):
    """|b - a| / |a| in percent (inf when a is 0 and b is not)."""
    if a == 0:
        return 0.0 if b == 0 else math.inf
    return abs(b - a) / abs(a) * 100.0
