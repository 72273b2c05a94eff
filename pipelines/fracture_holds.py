#!/usr/bin/python3
"""What holds the largest piece of a faces-mode run together (issue 14).

FRAGMENTS.h5 is fragfind's output for one snapshot of RUN.h5 (its
`/element_fragment` and `snapshot`); the largest fragment by mass is the
piece examined, as fragfind found it. For it this prints:
  - where it lies (z, r, theta of its elements' centroids on the mesh);
  - the faces between two of its elements, by the direction of their normal
    on the conforming mesh (hoop, axial, radial: the largest component of
    the line between the two centroids) and state: whole (its two sides
    share its nodes: unbroken, or broken but not split), cohesive (broken,
    some node pair short of delta_c) or open;
  - for the whole faces, the smaller of the two elements' damage over flaw
    factor (D / f), and the piece's median D / f and eps_p;
  - per snapshot with the fields, the share of the piece's elements that
    flow (eps_p_rate > 0), their median mean stress and von Mises stress,
    and their median D / f.
Needs the snapshot fields damage, fracture_factor, eps_p (and eps_p_rate,
pressure, von_mises for the history); hexahedra.
Usage: fracture_holds.py RUN.h5 FRAGMENTS.h5"""
import sys
from collections import defaultdict

import h5py
import numpy as np

# Faces of the 8-node hexahedron, the solver's local numbering
# (solver/fracture/include/solver/crack_topology.h, kHexFaces).
HEX_FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))
FPE = 6


def interior_faces(conn0, elements):
    """(element a, local face of a, element b) for each face two of `elements` share on the conforming mesh,
    a the one of smaller global id (the solver's side a)."""
    by_nodes = defaultdict(list)
    for e in elements:
        for k, lf in enumerate(HEX_FACES):
            by_nodes[tuple(sorted(conn0[e, list(lf)]))].append((e, k))
    return [tuple(v) for v in by_nodes.values() if len(v) == 2]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    f = h5py.File(sys.argv[1], "r")
    frag = h5py.File(sys.argv[2], "r")
    names = sorted(f["snapshots"].keys())
    snap = f["snapshots"][names[int(frag.attrs["snapshot"])]]
    el = f["mesh/elements"]
    conn0, eid = el["connectivity"][:], el["id"][:]
    x0 = f["mesh/nodes/position"][:]
    conn, mass = snap["elements/connectivity"][:], snap["elements/mass"][:]
    damage, factor, eps_p = snap["elements/damage"][:], snap["elements/fracture_factor"][:], snap["elements/eps_p"][:]
    of = frag["element_fragment"][:]
    ids, fmass = frag["fragments/id"][:], frag["fragments/mass"][:]
    big = np.where(of == ids[int(np.argmax(fmass))])[0]
    # the smallest d_max / delta_c of each broken face's open pairs
    opening = defaultdict(lambda: np.inf)
    if "cracks" in snap:
        for face, o in zip(snap["cracks/face"][:], snap["cracks/opening"][:]):
            opening[int(face)] = min(opening[int(face)], o)
    state = {}
    for (ea, ka), (eb, kb) in interior_faces(conn0, big):
        (a, k) = (ea, ka) if eid[ea] < eid[eb] else (eb, kb)
        if len(set(conn[ea]) & set(conn[eb])) >= 4:
            state[(ea, eb)] = "whole"
        else:
            state[(ea, eb)] = "cohesive" if opening[FPE * int(eid[a]) + k] < 1 else "open"
    centre = x0[conn0[big]].mean(axis=1)
    r, theta, z = np.hypot(centre[:, 0], centre[:, 1]), np.degrees(np.arctan2(centre[:, 1], centre[:, 0])), centre[:, 2]
    print(f"time {snap.attrs['time'] * 1e6:.1f} us: largest piece {len(big)} elements, {fmass.max() * 1e3:.1f} g, "
          f"{fmass.max() / frag.attrs['initial_debris_mass']:.3f} of the debris' initial mass")
    print(f"  z {z.min() * 1e3:.1f} to {z.max() * 1e3:.1f} mm, r {r.min() * 1e3:.1f} to {r.max() * 1e3:.1f} mm, "
          f"theta {theta.min():.1f} to {theta.max():.1f} deg")
    counts, ratio = defaultdict(int), defaultdict(list)
    for (ea, eb), s in state.items():
        c = x0[conn0[ea]].mean(axis=0)
        d = x0[conn0[eb]].mean(axis=0) - c
        er = np.array([c[0], c[1], 0.0]) / np.hypot(c[0], c[1])
        et = np.array([-er[1], er[0], 0.0])
        direction = ("radial", "hoop", "axial")[int(np.argmax([abs(d @ er), abs(d @ et), abs(d[2])]))]
        counts[(direction, s)] += 1
        if s == "whole":
            ratio[direction].append(min(damage[ea] / factor[ea], damage[eb] / factor[eb]))
    for direction in ("hoop", "axial", "radial"):
        line = (f"  {direction}-normal faces: whole {counts[(direction, 'whole')]}, cohesive "
                f"{counts[(direction, 'cohesive')]}, open {counts[(direction, 'open')]}")
        if ratio[direction]:
            q = np.percentile(ratio[direction], [10, 50, 90])
            line += f"; whole faces' smaller D / f of the two sides: 10% {q[0]:.2f}, median {q[1]:.2f}, 90% {q[2]:.2f}"
        print(line)
    print(f"  median D / f {np.median(damage[big] / factor[big]):.2f}, eps_p {np.median(eps_p[big]):.2f}")
    for name in names:
        g = f["snapshots"][name]["elements"]
        if not all(k in g for k in ("eps_p_rate", "pressure", "von_mises", "damage")):
            continue
        rate, p, vm, d = g["eps_p_rate"][:], g["pressure"][:], g["von_mises"][:], g["damage"][:]
        print(f"  {f['snapshots'][name].attrs['time'] * 1e6:.0f} us: flowing {np.mean(rate[big] > 0):.2f}, "
              f"mean stress {np.median(-p[big]) / 1e6:.0f} MPa, von Mises {np.median(vm[big]) / 1e6:.0f} MPa, "
              f"D / f {np.median(d[big] / factor[big]):.2f}")


if __name__ == "__main__":
    main()
