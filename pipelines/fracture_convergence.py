#!/usr/bin/python3
"""Does Test 2's fragment population converge with the mesh, in each fracture
mode? (issue 14, Validation.) For runs of the 45 degree sector at several
element sizes and flaw seeds, both modes, at their last snapshot:
  - the casing mass in single-element pieces (the casing's particles, each a
    converted element, and its fragments of one element);
  - the KS test of each run's full-cylinder population (fragments with whole
    particles) against the finest size's run of the same mode and seed, above
    1 and 10 grain (stats, with that run as [stats] reference_data; the
    effective counts are the sector's pieces, not the mirrored copies);
  - the Mott mass mu fitted above 10 grain (above every size's pile-up: 1.5
    element masses is 5 grain at 3 mm), per run, and the mean of the seeds
    with its standard error, against the finest size's within max(15%, two
    combined standard errors);
  - the paper's Fig. 10 (N(>=m), above 1 grain) and Fig. 9 (top 50 by rank) for both modes,
    one panel per mode, a line per size (seed 1 solid, the others thin).
fragfind (last snapshot, crack_open 1) and stats run here, their outputs in
each run's folder (fragments_end.h5, stats_end_*); they are remade when the
run is newer.
Usage: fracture_convergence.py OUT_PREFIX FRAGFIND STATS MODE:SIZE_MM:SEED:DIR ...
Writes OUT_PREFIX.csv (per run), OUT_PREFIX_summary.csv (per mode and size),
OUT_PREFIX.png (Fig. 10 and Fig. 9), and prints the summary."""
import csv
import os
import subprocess
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import fracture_lib as fl

GRAIN = 6.479891e-5  # kg
LOWER = (1, 10)      # grain: the KS bounds; the Mott fit is above the last
HERE = os.path.dirname(os.path.abspath(__file__))


def newer(a, b):
    return os.path.exists(a) and os.path.getmtime(a) >= os.path.getmtime(b)


def fragments_end(fragfind, d):
    out = os.path.join(d, "fragments_end.h5")
    run = os.path.join(d, "run.h5")
    if not newer(out, run):
        subprocess.run([fragfind, run, "--no-hulls", "-o", out, "--force", "--quiet", "--threads", "1"], check=True,
                       stdout=subprocess.DEVNULL)
    return out


def stats_end(stats, d, frag, lower_grain, reference):
    """stats on FRAG with [stats] edits; returns its output folder."""
    out = os.path.join(d, f"stats_end_{lower_grain}grain")
    scene = out + ".toml"
    edits = [f'stats.lower_mass="{lower_grain} grain"', 'stats.fit_lower="lower_mass"', "stats.plot_formats=[]",
             "stats.fit_bootstrap=0", 'stats.mass_unit="grain"',
             f'stats.reference_data="{os.path.abspath(reference)}"', 'stats.reference_label="finest"']
    text = subprocess.run([sys.executable, os.path.join(HERE, "scene_with.py"), os.path.join(d, "scene.toml")] + edits,
                          check=True, capture_output=True, text=True).stdout
    stale = not os.path.exists(scene) or open(scene).read() != text
    if stale or not newer(os.path.join(out, "summary.txt"), frag) or not newer(os.path.join(out, "summary.txt"), reference):
        with open(scene, "w") as f:
            f.write(text)
        subprocess.run([stats, frag, "-o", out, "--scene", scene, "--force", "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
    return out


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def casing_pieces(frag):
    with h5py.File(frag, "r") as f:
        m = f["fragments/mass"][()]
        n_el = f["fragments/n_elements"][()]
        pm = f["particles/mass"][()].sum() if "particles" in f and int(f["particles"].attrs["count"]) else 0.0
        initial = float(f.attrs["initial_debris_mass"])
        t = float(f.attrs["time"])
    return dict(time_us=t * 1e6, fragments=len(m), one_element=int((n_el == 1).sum()),
                single_pct=100 * (m[n_el == 1].sum() + pm) / initial, largest_pct=100 * m.max() / initial)


def main():
    prefix, fragfind, stats = sys.argv[1:4]
    runs = []
    for spec in sys.argv[4:]:
        mode, size, seed, d = spec.split(":", 3)
        if not os.path.exists(os.path.join(d, "run.h5")):
            print(f"fracture_convergence: {d}/run.h5 missing, left out")
            continue
        runs.append(dict(mode=mode, size_mm=float(size), seed=int(seed), dir=d))
    for r in runs:
        r["frag"] = fragments_end(fragfind, r["dir"])
        r.update(casing_pieces(r["frag"]))
    finest = {m: min(r["size_mm"] for r in runs if r["mode"] == m) for m in {r["mode"] for r in runs}}
    for r in runs:
        ref = next((q for q in runs if q["mode"] == r["mode"] and q["seed"] == r["seed"]
                    and q["size_mm"] == finest[r["mode"]]), None)
        r["reference"] = ref["dir"] if ref else ""
        for lo in LOWER:
            out = stats_end(stats, r["dir"], r["frag"], lo, ref["frag"] if ref else r["frag"])
            dist = {q["population"]: q for q in rows_of(os.path.join(out, "distances.csv"))}["with_particles"]
            same = ref is None or ref is r  # no finer run of this seed: no KS
            r[f"ks_d_{lo}"] = float("nan") if same else float(dist["ks_distance"])
            r[f"ks_p_{lo}"] = float("nan") if same else float(dist["ks_p_value"])
            r[f"n_eff_{lo}"] = float(dist["n_eff_model"])
            if lo == LOWER[-1]:
                fit = next(q for q in rows_of(os.path.join(out, "fits.csv"))
                           if q["population"] == "with_particles" and q["model"] == "mott")
                r["mu"], r["mu_se"] = float(fit["mu_grain"]), float(fit["mu_se_grain"])
                r["stats_dir"] = out
    cols = ["mode", "size_mm", "seed", "time_us", "fragments", "one_element", "single_pct", "largest_pct",
            "ks_d_1", "ks_p_1", "n_eff_1", "ks_d_10", "ks_p_10", "n_eff_10", "mu", "mu_se", "reference"]
    names = ["mode", "size_mm", "seed", "time_us", "fragments", "one_element_fragments", "single_element_mass_pct",
             "largest_pct", "ks_d_above_1_grain", "ks_p_above_1_grain", "n_eff_above_1_grain", "ks_d_above_10_grain",
             "ks_p_above_10_grain", "n_eff_above_10_grain", "mott_mu_above_10_grain", "mott_mu_se_grain",
             "reference_run"]
    runs.sort(key=lambda r: (r["mode"], -r["size_mm"], r["seed"]))

    def cell(v):
        return f"{v:.6g}" if isinstance(v, float) else v

    head = [["what", "Test 2 sector runs at their last snapshot; KS of fragments + whole particles (full cylinder) "
             "against the finest size of the same mode and seed; Mott mu above 10 grain (grain)"]]
    fl.write_csv(prefix + ".csv", head, names, [[cell(r[c]) for c in cols] for r in runs])

    def ks_min(g, lo):  # the smallest p over the seeds that have a finer run, and how many
        p = [r[f"ks_p_{lo}"] for r in g if not np.isnan(r[f"ks_p_{lo}"])]
        return f"{min(p):.2g} ({len(p)})" if p else ""

    summary = []
    for mode in sorted(finest):
        sizes = sorted({r["size_mm"] for r in runs if r["mode"] == mode}, reverse=True)
        fin = [r for r in runs if r["mode"] == mode and r["size_mm"] == finest[mode]]
        mu_f = np.mean([r["mu"] for r in fin])
        se_f = np.std([r["mu"] for r in fin], ddof=1) / np.sqrt(len(fin)) if len(fin) > 1 else fin[0]["mu_se"]
        for s in sizes:
            g = [r for r in runs if r["mode"] == mode and r["size_mm"] == s]
            mu = np.mean([r["mu"] for r in g])
            se = np.std([r["mu"] for r in g], ddof=1) / np.sqrt(len(g)) if len(g) > 1 else g[0]["mu_se"]
            tol = max(0.15 * mu_f, 2 * np.hypot(se, se_f))
            summary.append([mode, f"{s:g}", len(g), f"{np.mean([r['single_pct'] for r in g]):.3g}",
                            f"{np.mean([r['fragments'] for r in g]):.4g}", f"{mu:.4g}", f"{se:.2g}",
                            f"{mu / mu_f:.3g}", "yes" if abs(mu - mu_f) <= tol else "no",
                            ks_min(g, 1), ks_min(g, 10)])
    fl.write_csv(prefix + "_summary.csv", head,
                 ["mode", "size_mm", "seeds", "single_element_mass_pct_mean", "fragments_mean", "mott_mu_grain_mean",
                  "mott_mu_se_of_mean", "mu_over_finest", "mu_within_max_15pct_2se_of_finest",
                  "ks_p_above_1_grain_min_over_seeds (seeds)", "ks_p_above_10_grain_min_over_seeds (seeds)"], summary)
    print("mode, size mm, seeds, single-element %, fragments, Mott mu (grain) +- se, / finest, within, "
          "KS p >1 grain (min over seeds, seeds), KS p >10 grain")
    for s in summary:
        print("  " + ", ".join(str(x) for x in s))

    # Fig. 10 and Fig. 9 of the paper as model curves, one panel per mode.
    modes = sorted(finest)
    fig, axes = plt.subplots(2, len(modes), figsize=(6 * len(modes), 9), squeeze=False)
    colours = {}
    for j, mode in enumerate(modes):
        top_n_ge = 1.0
        for r in [q for q in runs if q["mode"] == mode]:
            c = colours.setdefault(r["size_mm"], f"C{len(colours)}")
            lw, a = (1.8, 1.0) if r["seed"] == 1 else (0.7, 0.6)
            lab = f"{r['size_mm']:g} mm" if r["seed"] == 1 else None
            cum = [q for q in rows_of(os.path.join(r["stats_dir"], "cumulative_with_particles.csv")) if q["run"] == "0"]
            m = np.array([float(q["mass_grain"]) for q in cum])
            n = np.array([float(q["n_ge"]) for q in cum])
            axes[0][j].step(m, n, where="post", color=c, lw=lw, alpha=a, label=lab)
            top_n_ge = max(top_n_ge, n[m >= LOWER[0]].max(initial=1.0))
            top = [q for q in rows_of(os.path.join(r["stats_dir"], "top_n.csv")) if q["run"] == "0"]
            axes[1][j].plot([float(q["rank"]) for q in top], [float(q["mass_grain"]) for q in top], color=c, lw=lw,
                            alpha=a, label=lab)
        axes[0][j].set(xscale="log", yscale="log", xlabel="fragment mass m [grain]", ylabel="N(>= m), full cylinder",
                       title=f"{mode} mode: cumulative count (Fig. 10)", xlim=(LOWER[0], None),
                       ylim=(0.8, 1.5 * top_n_ge))
        axes[1][j].set(yscale="log", xlabel="rank", ylabel="mass [grain]", title=f"{mode} mode: top 50 (Fig. 9)")
        for ax in axes[:, j]:
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(title="seed 1 (thick), 2-3 (thin)")
    fig.tight_layout()
    fig.savefig(prefix + ".png", dpi=80)
    print(f"fracture_convergence: wrote {prefix}.csv, {prefix}_summary.csv, {prefix}.png")


main()
