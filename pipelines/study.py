"""What the studies (pareto.py, stability.py, expansion.py) read from a run, in one
place: the run's cost (solver.time written by timed.py, cycles and elements of
run.h5), the expansion history at a probe ring and its terminal velocity, and
the Test 5 targets of docs/validation/targets.md."""
import csv
import os
import subprocess

import h5py
import numpy as np

# docs/validation/targets.md, "Expansion (Test 5)": the front enters the cylinder
# 8.89 cm of charge after initiation at D = 7.98 km/s; the outer surface moves
# at a nearly constant velocity from about 70 us after that; Gurney (cylinder,
# sqrt(2E) = 2.70 km/s, M/C = 5.74) gives 1.08 km/s.
T_ENTRY_S = 0.0889 / 7980.0
PLATEAU_FROM_US = 70.0
GURNEY_M_S = 1080.0
# expansion.py and docs/validation: the energy error counts from 5 us after entry
# (before that the released energy, its denominator, is still small).
ENERGY_FROM_US = 5.0


def read_time(run_dir, stage="solver"):
    """A stage's exit code, wall and CPU seconds from RUN_DIR/<stage>.time (timed.py)."""
    path = os.path.join(run_dir, f"{stage}.time")
    out = {}
    with open(path) as f:
        for line in f:
            k, _, v = line.partition(" = ")
            out[k.strip()] = v.strip()
    for k in ("exit_code", "wall_s", "cpu_s"):
        if k not in out:
            raise SystemExit(f"{path}: no field '{k}'")
    return int(out["exit_code"]), float(out["wall_s"]), float(out["cpu_s"])


class Run:
    """A run.h5: elements, cycles, history at one probe, provenance."""

    def __init__(self, path, probe):
        self.path = path
        with h5py.File(path, "r") as f:
            h = f["history"]
            key = f"probe_{probe}_radius"
            if key not in h:
                raise SystemExit(f"{path}: no dataset /history/{key} (probe '{probe}' not in the scene)")
            self.tau_us = (h["time"][()] - T_ENTRY_S) * 1e6
            self.radius = h[key][()]
            self.velocity = h[f"probe_{probe}_velocity"][()]
            self.energy_error = h["energy_error"][()]
            self.cycles = int(h["cycle"][()][-1])
            self.elements = int(f["mesh/elements/id"].shape[0])
            p = f["provenance"].attrs
            text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # fixed-length strings: bytes
            self.git_hash = text(p["git_hash"])
            self.date = text(p["date"])
            self.threads = int(p["threads"])

    def terminal_velocity(self):
        """Mean radial velocity of the probe ring from PLATEAU_FROM_US after entry to the end."""
        m = self.tau_us >= PLATEAU_FROM_US
        if not m.any():
            raise SystemExit(f"{self.path}: the run ends {self.tau_us[-1]:.1f} us after entry, "
                             f"before the plateau ({PLATEAU_FROM_US} us)")
        return float(np.mean(self.velocity[m]))

    def max_energy_error(self):
        m = self.tau_us > ENERGY_FROM_US
        return float(np.nanmax(np.abs(self.energy_error[m]))) if m.any() else float("nan")

    def radius_error(self, ref):
        """Largest |R - R_ref| / R_ref over the reference's times after entry (the paper's
        measure: its simulation was within 3% of every measured radius)."""
        m = (ref.tau_us >= 0) & (ref.tau_us <= self.tau_us[-1])
        r = np.interp(ref.tau_us[m], self.tau_us, self.radius)
        return float(np.max(np.abs(r - ref.radius[m]) / ref.radius[m]))


def write_csv(path, header_rows, columns, rows):
    """CSV with '#' header lines, written under a temporary name and renamed."""
    with open(path + ".tmp", "w", newline="") as f:
        for h in header_rows:
            f.write("# " + h.replace("\n", " ") + "\n")
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(rows)
    os.replace(path + ".tmp", path)


def gnuplot(script, png):
    """Runs a gnuplot script whose output is PNG.tmp, then renames it to PNG."""
    subprocess.run(["gnuplot"], input=script.replace("@OUT@", png + ".tmp"), text=True, check=True)
    os.replace(png + ".tmp", png)
