#!/usr/bin/python3
"""Have the fragments of a run separated? (issue 4, Validation: the fragment
count and the fifty largest masses change by less than 1% over the last
10 us.) Reads a fragments.h5 written by fragfind with several --time values
(/times/<i>) and the run it came from; writes OUT.csv (per time: fragments,
particles, the fifty largest masses) and prints, for each time, the change
from the time 10 us before (or the nearest earlier one), and the run's
particles and energy error.
In a sector of angle A the fifty largest of the sector stand for about the
50 x 360/A largest of the full cylinder; the check is also made on the
sector's ceil(50 A/360) largest, which stand for the full cylinder's fifty,
and on the full cylinder the sector stands for: each fragment of mass m
touching p symmetry planes is one of (360/A) m / M copies of its mirrored
mass M = 2^p m (fragfind's mirrored_mass: a fragment on a plane joins its
image there); that cylinder's fragment count and fifty largest masses.
Usage: fracture_separation.py FRAGMENTS.h5 RUN.h5 OUT_PREFIX [WINDOW_US] [WALL_FILE]"""
import sys

import h5py
import numpy as np

import fracture_lib as fl

TOP = 50
LIMIT_PERCENT = 1.0

frag_path, run_path, prefix = sys.argv[1:4]
window = float(sys.argv[4]) * 1e-6 if len(sys.argv) > 4 else 10e-6
wall = open(sys.argv[5]).read().strip() if len(sys.argv) > 5 else "not recorded"

states = []
with h5py.File(frag_path, "r") as f:
    groups = [f["times"][k] for k in sorted(f["times"].keys())] if "times" in f else [f]
    for g in groups:
        m = g["fragments/mass"][()]
        mirrored = g["fragments/mirrored_mass"][()]
        n_el = g["fragments/n_elements"][()]
        npart = int(g["particles"].attrs["count"]) if "particles" in g else 0
        pm = g["particles/mass"][()].sum() if npart else 0.0
        states.append(dict(t=float(g.attrs["time"]), n=len(m), top=np.sort(m)[::-1][:TOP], n_el=n_el, m=m,
                           mirrored=mirrored,
                           single=int((n_el == 1).sum()), particles=npart, particle_mass=pm,
                           mass=m.sum(), initial=float(g.attrs["initial_debris_mass"])))
with h5py.File(run_path, "r") as run:
    h = run["history"]
    t, err = h["time"][()], h["energy_error"][()]
    cycles = int(h["cycle"][()][-1])
    n_elements = run["mesh/elements/id"].shape[0]
    last = fl.snapshots(run)[-1][1]
    n_particles = int(last["particles"].attrs["count"])
    mat = last["particles/material"][()]
    names = [n.decode() if isinstance(n, bytes) else n for n in run["mesh/materials/name"][()]]
    by_material = {names[i]: int((mat == i).sum()) for i in np.unique(mat)}
    cmd = fl.command_of(run)
    domain = fl.text(run["mesh"].attrs["domain"])
    angle = float(run["mesh"].attrs["sector_angle"])

top_eq = int(np.ceil(TOP * angle / (2 * np.pi) - 1e-9))  # the sector's share of the full cylinder's fifty
images = 2 * np.pi / angle if domain == "sector3d" else 1.0
for s in states:  # the full cylinder: copies of each mirrored fragment
    copies = np.rint(images * s["m"] / s["mirrored"]).astype(int) if len(s["m"]) else np.zeros(0, int)
    s["full_n"] = int(copies.sum())
    s["full_top"] = np.sort(np.repeat(s["mirrored"], copies))[::-1][:TOP]


def worst_change(ref, s, k):
    k = min(k, len(s["top"]), len(ref["top"]))
    return max((fl.percent_change(a, b) for a, b in zip(ref["top"][:k], s["top"][:k])), default=np.nan)


rows = []
for i, s in enumerate(states):
    # The reference: the latest earlier time at least `window` before.
    ref = next((r for r in reversed(states[:i]) if r["t"] <= s["t"] - window * (1 - 1e-6)), None)
    dn = fl.percent_change(ref["n"], s["n"]) if ref else np.nan
    dtop = worst_change(ref, s, TOP) if ref else np.nan
    deq = worst_change(ref, s, top_eq) if ref else np.nan
    dsum = fl.percent_change(ref["top"].sum(), s["top"].sum()) if ref else np.nan
    dfn = fl.percent_change(ref["full_n"], s["full_n"]) if ref else np.nan
    dfull = max((fl.percent_change(a, b) for a, b in zip(ref["full_top"], s["full_top"])), default=np.nan) if ref else np.nan
    s.update(dn=dn, dtop=dtop, deq=deq, dsum=dsum, dfn=dfn, dfull=dfull, ref=ref["t"] if ref else np.nan)
    rows.append([f"{s['t'] * 1e6:.2f}", s["n"], s["single"], s["particles"], f"{s['mass']:.6g}",
                 f"{s['particle_mass']:.6g}", f"{s['initial']:.6g}",
                 "" if np.isnan(dn) else f"{dn:.3f}", "" if np.isnan(dtop) else f"{dtop:.3f}",
                 "" if np.isnan(dsum) else f"{dsum:.3f}", "" if np.isnan(deq) else f"{deq:.3f}", s["full_n"],
                 "" if np.isnan(dfn) else f"{dfn:.3f}", "" if np.isnan(dfull) else f"{dfull:.3f}"] + [f"{x:.6g}" for x in s["top"]])
fl.write_csv(prefix + ".csv",
             [("fragments", frag_path), ("run", run_path), ("command", cmd),
              ("changes in percent from the latest time at least", f"{window * 1e6:g} us", "before")],
             ["time_us", "fragments", "one_element_fragments", "particles", "fragment_mass_kg",
              "particle_mass_kg", "initial_debris_mass_kg", "count_change_pct", "top50_max_change_pct",
              "top50_sum_change_pct", "top_sector_share_max_change_pct", "full_cylinder_fragments",
              "full_cylinder_count_change_pct", "full_cylinder_top50_max_change_pct"] + [f"mass_{i + 1}_kg" for i in range(TOP)], rows)

after = t > 5e-6
print(f"{run_path}: {domain}, {np.degrees(angle):g} deg, {n_elements} elements, {cycles} cycles to "
      f"{t[-1] * 1e6:.1f} us; wall {wall}; particles at the end {n_particles} "
      f"({', '.join(f'{k} {v}' for k, v in by_material.items())}); energy error: at most "
      f"{np.nanmax(np.abs(err[after])):.2e} after 5 us, {err[-1]:.2e} at the end")
for s in states:
    ch = ("" if np.isnan(s["dn"]) else
          f"; from {s['ref'] * 1e6:.1f} us: count {s['dn']:.2f}%, top {TOP} worst {s['dtop']:.2f}%, sum {s['dsum']:.2f}%, "
          f"top {top_eq} worst {s['deq']:.2f}%; full cylinder {s['full_n']} fragments: count {s['dfn']:.2f}%, "
          f"top {TOP} worst {s['dfull']:.2f}%")
    print(f"  {s['t'] * 1e6:6.1f} us: {s['n']} fragments ({s['single']} of one element), {s['particles']} debris particles, "
          f"largest {s['top'][0]:.4g} kg, top {TOP} sum {s['top'].sum():.4g} kg, in fragments "
          f"{s['mass'] / s['initial'] * 100:.1f}% of the debris mass, in particles {s['particle_mass'] / s['initial'] * 100:.1f}%{ch}")
end = states[-1]
if np.isnan(end["dn"]):
    print(f"  separated: cannot tell (no time {window * 1e6:g} us before the last)")
else:
    for what, dn, d in ((f"the sector's count and each of its {TOP} largest", end["dn"], end["dtop"]),
                        (f"the sector's count and each of its {top_eq} largest", end["dn"], end["deq"]),
                        (f"the full cylinder's count and each of its {TOP} largest", end["dfn"], end["dfull"])):
        ok = dn < LIMIT_PERCENT and d < LIMIT_PERCENT
        print(f"  separated ({what} within {LIMIT_PERCENT}% over the last {window * 1e6:g} us): {'yes' if ok else 'NO'}")
    for what, kn, kt in (("sector", "dn", "dtop"), ("full cylinder", "dfn", "dfull")):
        held = [s["t"] * 1e6 for s in states if s[kn] < LIMIT_PERCENT and s[kt] < LIMIT_PERCENT]
        print(f"  {what}: count and each of the {TOP} largest within {LIMIT_PERCENT}% over the {window * 1e6:g} us "
              f"before: first at " + (f"{held[0]:.1f} us; at {len(held)} of the {len(states) - 1} times "
                                     f"({', '.join(f'{x:g}' for x in held)} us)" if held else "no time"))
        first = next((s for s in states if not np.isnan(s[kn]) and all(
            r[kn] < LIMIT_PERCENT and r[kt] < LIMIT_PERCENT for r in states[states.index(s):])), None)
        print(f"  {what}: count and top {TOP} within {LIMIT_PERCENT}% per {window * 1e6:g} us from every time on from "
              f"{first['t'] * 1e6:.1f} us" if first else f"  {what}: count and top {TOP} never settled through the last time")
