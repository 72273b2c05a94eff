#!/usr/bin/python3
"""Nothing ahead of a detonation front lights or moves (issue #15, section 1).
Reads a run of tests/solver/data/lit_tube.toml (the charge lit on the axis at
z = 0) and, at each snapshot, checks that no charge element whose centroid
lies more than one element length (0.5 mm) beyond the front's distance D t
from the initiation point has a burn fraction above 0.01, and that no node
of the tube's outer surface beyond the front moves faster than 1 m/s radially.
With FORM = compression the charge is never lit (the form has no lighting
time and nothing shocks it): every burn fraction is 0 and nothing moves.
Usage: check_lit_tube.py RUN.h5 FORM"""
import sys

import h5py
import numpy as np

D = 7980.0  # Composition B detonation speed [m/s] (data/materials.toml)
CELL = 0.5e-3  # the scene's element size [m]
run, form = sys.argv[1:3]
bad = []
with h5py.File(run, "r") as h:
    conn = h["mesh/elements/connectivity"][()]
    x0 = h["mesh/nodes/position"][()]
    names = list(h["mesh/materials/name"].asstr()[()])
    charge = h["mesh/elements/material"][()] == names.index("composition_b")
    outer = h["mesh/nodesets/outer_surface/nodes"][()]
    centroid = x0[conn].mean(axis=1)
    dist = np.hypot(centroid[:, 0], centroid[:, 1])
    for k in sorted(h["snapshots"].keys()):
        s = h["snapshots"][k]
        t = float(s.attrs["time"])
        F = s["elements/burn_fraction"][()]
        v = s["nodes/velocity"][()]
        front = D * t if form != "compression" else 0.0
        lit = charge & (F > 0.01)
        ahead = lit & (dist > front + CELL)
        moving = outer[np.abs(v[outer, 0]) > 1.0]
        moving_ahead = moving[x0[moving, 1] > front] if form != "compression" else moving
        lead = (dist[lit].max() - front) * 1e3 if lit.any() else float("nan")
        print(f"{form} t = {t * 1e6:.1f} us: front {front * 1e3:.1f} mm, {lit.sum()} charge elements lit, "
              f"the furthest {lead:+.2f} mm from the front; {len(moving)} outer-wall nodes moving, "
              f"{len(moving_ahead)} of them ahead of the front")
        if form == "compression" and (F.max() > 0 or len(moving)):
            bad.append(f"t = {t * 1e6:.1f} us: the unlit charge burnt (largest F {F.max():g}) or the wall moved")
        if ahead.any():
            bad.append(f"t = {t * 1e6:.1f} us: {ahead.sum()} charge elements lit more than {CELL * 1e3} mm ahead of the front")
        if form != "compression" and len(moving_ahead):
            bad.append(f"t = {t * 1e6:.1f} us: {len(moving_ahead)} outer-wall nodes move ahead of the front")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
