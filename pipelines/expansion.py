#!/usr/bin/python3
"""Expansion history of a run at one probe ring, against the Test 5 targets of
docs/validation/targets.md, "Expansion (Test 5)": writes a CSV (time after the front enters the cylinder,
mean outer radius, radial velocity) and a PNG of both, and prints the key figures.
Usage: expansion.py RUN.h5 PROBE OUT_PREFIX [FRONT_ENTRY_S]"""
import csv
import subprocess
import sys

import h5py
import numpy as np

import study

run, probe, prefix = sys.argv[1:4]
t_entry = float(sys.argv[4]) if len(sys.argv) > 4 else study.T_ENTRY_S
with h5py.File(run, "r") as f:
    h = f["history"]
    t = h["time"][()]
    r = h[f"probe_{probe}_radius"][()]
    v = h[f"probe_{probe}_velocity"][()]
    err = h["energy_error"][()]
    cycles = int(h["cycle"][()][-1])
    n_el = f["mesh/elements/id"].shape[0]
    rec = f["provenance"].attrs
    cmd = rec["command_line"]
    cmd = cmd.decode() if isinstance(cmd, bytes) else cmd  # fixed-length strings: bytes in h5py
tau = (t - t_entry) * 1e6
r0 = r[0]
strain = (r - r0) / r0
onset = next((tau[i] for i in range(len(r)) if r[i] - r0 > 1e-4 * r0), float("nan"))
def at(x):
    return float(np.interp(x, tau, v)) if tau[0] <= x <= tau[-1] else float("nan")
with open(prefix + ".csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["# run", run, "probe", probe, "command", cmd])
    w.writerow(["t_after_entry_us", "radius_mm", "radial_velocity_m_s", "hoop_strain", "energy_error"])
    step = max(1, len(t) // 400)
    for i in list(range(0, len(t), step)) + [len(t) - 1]:
        w.writerow([f"{tau[i]:.4f}", f"{r[i]*1e3:.5f}", f"{v[i]:.3f}", f"{strain[i]:.5f}", f"{err[i]:.3e}"])
gp = f"""set terminal pngcairo size 1000,700
set output '{prefix}.png'
set datafile separator ','
set multiplot layout 2,1 title 'Test 5 expansion at probe {probe}: outer radius and radial velocity'
set grid
set xrange [-5:*]
set xlabel 'time after the front enters the cylinder [us]'
set ylabel 'radius [mm]'
set key left top
plot '{prefix}.csv' every ::2 using 1:2 with lines lw 2 title 'this code', 1/0 notitle
set ylabel 'radial velocity [m/s]'
set yrange [0:1300]
set label 'test: about 1.0 km/s from 70 us' at graph 0.62, graph 0.84
set label 'Gurney 1.08 km/s' at graph 0.05, graph 0.88
plot '{prefix}.csv' every ::2 using 1:3 with lines lw 2 title 'this code', \
     '+' using ($1 >= 70 ? $1 : 1/0):(1000) with lines dt 2 lc 'black' notitle, \
     1080 with lines dt 3 lc 'gray' notitle
unset multiplot
"""
subprocess.run(["gnuplot"], input=gp, text=True, check=True)
print(f"elements {n_el}, cycles {cycles}, onset of motion {onset:.1f} us after entry (test: ~25 us), "
      f"velocity at 50/70/end us: {at(50):.0f} / {at(70):.0f} / {v[-1]:.0f} m/s (test ~1000 by 70 us; Gurney 1080), "
      f"max energy error {np.nanmax(np.abs(err[tau > study.ENERGY_FROM_US])):.2e}")
