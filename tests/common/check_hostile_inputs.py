#!/usr/bin/env python3
"""Hostile inputs are refused (issue #16, "Non-finite and out-of-range numbers pass").

Table-driven: each case runs one tool on one hostile input (a scene key, a
command-line option, a dataset of an HDF5 input, a scene path) with a timeout
and expects the documented refusal: exit 3 (bad input) or 2 (bad command
line), never 0, 4 (numerical failure), 70 (internal), 134/139 (abort, crash)
or a hang, and a message that names what was wrong (the file and the key, the
option, or the file, the dataset and the row).

Usage: check_hostile_inputs.py BUILD_DIR WORK_DIR
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

BUILD, WORK = sys.argv[1], sys.argv[2]
TOOL = {t: os.path.join(BUILD, t, t) for t in ("mesher", "solver", "fragfind", "subgrid", "stats")}
TIMEOUT = 60

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from small_scene import BASE  # noqa: E402  (a small scene whose pipeline runs in seconds)


def scene_with(section, key, value):
    """BASE with `key = value` set in [section] (replaced if present, else added)."""
    lines = BASE.splitlines()
    out, cur, done = [], None, False
    for ln in lines:
        s = ln.strip()
        if s.startswith("["):
            if cur == section and not done:
                out.append(f"{key} = {value}")
                done = True
            cur = s.strip("[]")
            out.append(ln)
            continue
        if cur == section and not done and s.split("=")[0].strip() == key:
            out.append(f"{key} = {value}")
            done = True
            continue
        out.append(ln)
    if not done:
        if cur == section:
            out.append(f"{key} = {value}")
        else:
            out += ["", f"[{section}]", f"{key} = {value}"]
    return "\n".join(out) + "\n"


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


results = []  # (name, ok, detail)


def run(args, timeout=TIMEOUT):
    try:
        p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout, text=True,
                           errors="replace")
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        return "timeout", ""


def expect_refused(name, args, codes, needles, timeout=TIMEOUT):
    rc, out = run(args, timeout)
    missing = [n for n in needles if n not in out]
    ok = rc in codes and not missing
    detail = f"rc={rc}" + (f", message lacks {missing}" if missing else "")
    results.append((name, ok, detail + ("" if ok else "\n      " + out.strip()[-600:].replace("\n", "\n      "))))


def expect_ok(name, args, check=None):
    rc, out = run(args)
    ok = rc == 0 and (check is None or check())
    results.append((name, ok, f"rc={rc}" + ("" if ok else "\n      " + out.strip()[-600:])))


os.makedirs(WORK, exist_ok=True)
S = os.path.join(WORK, "scenes")
shutil.rmtree(S, ignore_errors=True)
os.makedirs(S)

# ---- 1. Scene keys: every number finite and in its declared range, at parse.
SCENE_CASES = [
    ("solver", "hourglass", "nan"),
    ("explosive", "initiation_point", "[nan, 0, 0]"),
    ("solver", "initiation_time", "nan"),
    ("solver", "end_time", "inf"),
    ("solver", "max_energy_error", "nan"),
    ("solver", "max_energy_error", "-1"),
    ("solver", "checkpoint_interval", "nan"),
    ("solver", "max_retries", "4294967296"),
    ("solver", "q_linear", "nan"),
    ("solver", "q_quadratic", "inf"),
    ("solver", "dt_factor", '"nan s"'),
    ("solver", "output_times", '["1 us", "-2 us"]'),
    ("solver", "history_interval", "0"),
    ("mesh", "wall_elements", "4294967298"),
    ("mesh", "size", "inf"),
    ("mesh", "size", "1e-15"),
    ("mesh", "size", '"-2 mm"'),
    ("mesh", "max_memory", "-1"),
    ("mesh", "core_ratio", "nan"),
    ("domain", "sector_angle", "nan"),
    ("scene", "seed", "-1"),
    ("fracture", "weibull_shape", "nan"),
    ("fracture", "failure_pressure", "-inf"),
    ("fragfind", "damage_threshold", "nan"),
    ("fragfind", "lump_below", "-1"),
    ("subgrid", "density", "-7800"),
    ("subgrid", "fracture_toughness", "inf"),
    ("subgrid", "max_children", "4294967297"),
    ("stats", "lower_mass", "nan"),
    ("stats", "top_n", "-3"),
]
for i, (sec, key, val) in enumerate(SCENE_CASES):
    p = write(os.path.join(S, f"key{i:02d}.toml"), scene_with(sec, key, val))
    expect_refused(f"scene [{sec}] {key} = {val}", [TOOL["mesher"], p, "-o", os.path.join(WORK, "x.h5"), "--force"],
                   {3}, [p, f"'{key}'"])

# [[part]] keys (arrays of tables): the first part's value replaced.
PART_CASES = [("outer_radius", "inf"), ("outer_radius", "1e300"), ("velocity", "[nan, 0, 0]"),
              ("z_max", "-inf"), ("inner_radius", "-1e-3")]
for i, (key, val) in enumerate(PART_CASES):
    text = BASE.replace({"outer_radius": 'outer_radius = "30 mm"', "velocity": "velocity = [0.0, 0.0, 0.0]",
                         "z_max": 'z_max = "40 mm"', "inner_radius": 'inner_radius = "20 mm"'}[key],
                        f"{key} = {val}", 1)
    p = write(os.path.join(S, f"part{i:02d}.toml"), text)
    expect_refused(f"scene [[part]] {key} = {val}", [TOOL["mesher"], p, "-o", os.path.join(WORK, "x.h5"), "--force"],
                   {3}, [p, f"'{key}'"])

# 2D vectors (issue #15): one convention, the mesh's coordinates ((r, z) or
# (x, y)); a vector that means nothing in the domain is refused, naming the
# file and the key: a 3D-style velocity or wall normal, an axial initiation
# point in plane strain, a normal with no in-plane component, r < 0.
AXI = BASE.replace('kind = "sector"\nsector_angle = "45 deg"', 'kind = "axisymmetric"')
PLANE = BASE.replace('kind = "sector"\nsector_angle = "45 deg"',
                     'kind = "plane_strain"\nsector_angle = "360 deg"\nsection_z = "20 mm"')
WALL = '\n[[boundary]]\nkind = "rigid_wall"\npoint = [0.0, 0.0]\nnormal = {}\n'
VECTOR_CASES = [
    ("axisymmetric velocity [0, 0, -100]", AXI.replace("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 0.0, -100.0]"),
     "velocity"),
    ("axisymmetric wall normal [0, 0, -1]", AXI + WALL.format("[0.0, 0.0, -1.0]"), "normal"),
    ("plane-strain wall normal [0, 0, 1]", PLANE + WALL.format("[0.0, 0.0, 1.0]"), "normal"),
    ("axisymmetric wall normal [0, 0]", AXI + WALL.format("[0.0, 0.0]"), "normal"),
    ("plane-strain initiation point at z = 20 mm",
     PLANE.replace("initiation_point = [0.0, 0.0, 0.0]", 'initiation_point = [0.0, 0.0, "20 mm"]'), "initiation_point"),
    ("axisymmetric initiation point at r < 0",
     AXI.replace("initiation_point = [0.0, 0.0, 0.0]", 'initiation_point = ["-1 mm", 0.0]'), "initiation_point"),
    ("3D velocity of 2 numbers", BASE.replace("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 100.0]"), "velocity"),
]
for i, (what, text, key) in enumerate(VECTOR_CASES):
    p = write(os.path.join(S, f"vector{i:02d}.toml"), text)
    expect_refused(f"scene {what}", [TOOL["mesher"], p, "-o", os.path.join(WORK, "x.h5"), "--force"],
                   {3}, [p, f"'{key}'"])
p = write(os.path.join(S, "vector_ok.toml"), AXI.replace("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, -100.0]") +
          WALL.format("[0.0, -1.0]"))
expect_ok("scene axisymmetric velocity [0, -100] and wall normal [0, -1] (mesh coordinates)",
          [TOOL["mesher"], p, "-o", os.path.join(WORK, "vector_ok.h5"), "--force", "--quiet"])

# Material values: the library's checks apply to a scene's overrides.
for i, (key, val) in enumerate([("jc_A", "nan"), ("density", "-7870"), ("shear_modulus", "inf"), ("jc_D3", "nan")]):
    p = write(os.path.join(S, f"mat{i:02d}.toml"), BASE + f"\n[materials.armco_iron]\n{key} = {val}\n")
    expect_refused(f"scene [materials.armco_iron] {key} = {val}",
                   [TOOL["mesher"], p, "-o", os.path.join(WORK, "x.h5"), "--force"], {3}, [p, f"'{key}'"])

# ---- 2. Scene paths: only a regular file of at most 16 MiB.
fifo = os.path.join(S, "fifo.toml")
os.mkfifo(fifo)
big = os.path.join(S, "big.toml")
with open(big, "w") as f:
    f.write(BASE)
    f.write(("# " + "x" * 1000 + "\n") * (17 * 1024))
folder = os.path.join(S, "folder.toml")
os.makedirs(folder)
for what, path in [("/dev/zero", "/dev/zero"), ("a FIFO", fifo), ("a folder", folder), ("a 17 MiB file", big)]:
    expect_refused(f"scene path {what}", [TOOL["mesher"], path, "-o", os.path.join(WORK, "x.h5"), "--force"],
                   {3}, [path], timeout=20)

# ---- 3. The pipeline's files, good, for the option and dataset cases.
good = write(os.path.join(WORK, "good.toml"), BASE)
mesh = os.path.join(WORK, "mesh.h5")
runf = os.path.join(WORK, "run.h5")
frags = os.path.join(WORK, "fragments.h5")
debris = os.path.join(WORK, "debris.h5")
expect_ok("pipeline: mesher", [TOOL["mesher"], good, "-o", mesh, "--force", "--quiet"])
expect_ok("pipeline: solver", [TOOL["solver"], mesh, "-o", runf, "--force", "--quiet"])
expect_ok("pipeline: fragfind", [TOOL["fragfind"], runf, "-o", frags, "--force", "--quiet"])
expect_ok("pipeline: subgrid", [TOOL["subgrid"], frags, "-o", debris, "--force", "--quiet", "--power-law-exponent", "1.8"])
if not all(ok for _, ok, _ in results[-4:]):
    for name, ok, d in results:
        print(("ok   " if ok else "FAIL ") + name + ": " + d)
    sys.exit(1)

# ---- 4. Command-line options: finite, in range, integers without wrap-around.
x = os.path.join(WORK, "x.h5")
OPTION_CASES = [
    ("mesher", [good, "-o", x, "--force", "--size", "-0.002"], "--size"),
    ("mesher", [good, "-o", x, "--force", "--size", "0"], "--size"),
    ("mesher", [good, "-o", x, "--force", "--size", "nan"], "--size"),
    ("mesher", [good, "-o", x, "--force", "--size", "inf"], "--size"),
    ("mesher", [good, "-o", x, "--force", "--wall-elements", "-1"], "--wall-elements"),
    ("mesher", [good, "-o", x, "--force", "--wall-elements", "4294967298"], "--wall-elements"),
    ("mesher", [good, "-o", x, "--force", "--max-memory", "-1"], "--max-memory"),
    ("mesher", [good, "-o", x, "--force", "--threads", "-1"], "--threads"),
    ("mesher", [good, "-o", x, "--force", "--threads", "4294967296"], "--threads"),
    ("fragfind", [runf, "-o", x, "--force", "--damage-threshold", "nan"], "--damage-threshold"),
    ("fragfind", [runf, "-o", x, "--force", "--lump-below", "-1 grain"], "--lump-below"),
    ("fragfind", [runf, "-o", x, "--force", "--time", "nan"], "--time"),
    ("subgrid", [frags, "-o", x, "--force", "--density", "-5"], "--density"),
    ("subgrid", [frags, "-o", x, "--force", "--fracture-toughness", "nan"], "--fracture-toughness"),
    ("subgrid", [frags, "-o", x, "--force", "--max-children", "4294967296"], "--max-children"),
    ("subgrid", [frags, "-o", x, "--force", "--power-law-exponent", "inf"], "--power-law-exponent"),
]
for tool, args, opt in OPTION_CASES:
    expect_refused(f"{tool} {' '.join(args[3:])}", [TOOL[tool]] + args, {2}, [opt])
# A size that passes the range but would wrap the element counts around.
expect_refused("mesher --size 1e-300", [TOOL["mesher"], good, "-o", x, "--force", "--size", "1e-300"], {3},
               [good, "'size'"])


# ---- 5. HDF5 inputs: the values a reader uses are checked, naming file, dataset, row.
def tampered(src, name, edit):
    dst = os.path.join(WORK, name)
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def set_value(path, index, value):
    def edit(f):
        d = f[path]
        a = d[()]
        a[index] = value
        d[...] = a
    return edit


def huge(path, cols):
    def edit(f):
        units = f[path].attrs.get("units")
        dtype = f[path].dtype
        del f[path]
        shape = (2 ** 40,) if cols == 1 else (2 ** 40, cols)
        chunks = (1024,) if cols == 1 else (1024, cols)
        d = f.create_dataset(path, shape=shape, dtype=dtype, chunks=chunks)
        if units is not None:
            d.attrs["units"] = units
    return edit


with h5py.File(runf, "r") as f:
    last = sorted(f["snapshots"].keys())[-1]
H5_CASES = [
    ("solver", mesh, "elements/mass", 0, float("nan"), "mesh_mass_nan.h5"),
    ("solver", mesh, "elements/mass", 1, -1.0, "mesh_mass_neg.h5"),
    ("solver", mesh, "elements/volume", 2, -1e-6, "mesh_vol_neg.h5"),
    ("solver", mesh, "nodes/position", (3, 1), float("inf"), "mesh_pos_inf.h5"),
    ("solver", mesh, "parts/velocity", (0, 0), float("nan"), "mesh_vel_nan.h5"),
    ("fragfind", runf, f"snapshots/{last}/nodes/velocity", (0, 2), float("nan"), "run_vel_nan.h5"),
    ("fragfind", runf, f"snapshots/{last}/nodes/position", (5, 0), float("-inf"), "run_pos_inf.h5"),
    ("fragfind", runf, "mesh/elements/mass", 0, float("nan"), "run_mass_nan.h5"),
    ("subgrid", frags, "materials/density", 0, -7870.0, "frag_density_neg.h5"),
    ("subgrid", frags, "fragments/mass", 0, float("nan"), "frag_mass_nan.h5"),
    ("stats", frags, "fragments/mass", 0, float("inf"), "frag_mass_inf.h5"),
    ("stats", frags, "fragments/mass", 0, float("nan"), "frag_mass_nan2.h5"),
    ("stats", frags, "fragments/velocity", (0, 1), float("nan"), "frag_vel_nan.h5"),
    ("stats", debris, "debris/mass", 0, -1.0, "debris_mass_neg.h5"),
]
for tool, src, dpath, index, value, name in H5_CASES:
    with h5py.File(src, "r") as f:
        if dpath not in f:
            results.append((f"{tool} {name}: {dpath}", False, f"no dataset {dpath} in {src}"))
            continue
    p = tampered(src, name, set_value(dpath, index, value))
    row = index if isinstance(index, int) else index[0]
    args = [TOOL[tool], p, "-o", os.path.join(WORK, "out_" + name.replace(".h5", "")), "--force"]
    if tool == "subgrid":
        args += ["--power-law-exponent", "1.8"]
    expect_refused(f"{tool} {dpath}[{index}] = {value}", args, {3}, [p, "/" + dpath, f"row {row}"])

# Attributes the readers use: times, masses, the sector angle.
def set_attr(path, attr, value):
    def edit(f):
        f[path].attrs[attr] = value
    return edit


for tool, src, gpath, attr, value, name in [
        ("fragfind", runf, f"snapshots/{last}", "time", float("nan"), "run_time_nan.h5"),
        ("fragfind", runf, f"snapshots/{last}", "time", -1e-6, "run_time_neg.h5"),
        ("subgrid", frags, "/", "time", float("nan"), "frag_time_nan.h5"),
        ("stats", frags, "/", "initial_debris_mass", float("-inf"), "frag_initial_mass.h5"),
        ("solver", mesh, "/", "sector_angle", float("nan"), "mesh_angle_nan.h5")]:
    p = tampered(src, name, set_attr(gpath, attr, value))
    args = [TOOL[tool], p, "-o", os.path.join(WORK, "out_" + name.replace(".h5", "")), "--force"]
    if tool == "subgrid":
        args += ["--power-law-exponent", "1.8"]
    expect_refused(f"{tool} {gpath} attribute {attr} = {value}", args, {3}, [p, f"'{attr}'"])

# Declared sizes beyond what the file holds: refused before allocating.
with h5py.File(runf, "r") as f:
    run_mesh_pos = "mesh/nodes/position" if "mesh/nodes/position" in f else None
for tool, src, dpath, cols, name in [("solver", mesh, "nodes/position", 3, "mesh_huge.h5"),
                                     ("fragfind", runf, run_mesh_pos, 3, "run_huge.h5"),
                                     ("stats", frags, "fragments/mass", 1, "frag_huge.h5")]:
    if dpath is None:
        results.append((f"{tool} {name}", False, "no dataset to enlarge"))
        continue
    p = tampered(src, name, huge(dpath, cols))
    expect_refused(f"{tool} {dpath} declaring 2^40 rows",
                   [TOOL[tool], p, "-o", os.path.join(WORK, "out_" + name.replace(".h5", "")), "--force"],
                   {3}, [p, "/" + dpath], timeout=30)

# ---- 6. Messages: the scene's density against the mesh's masses; output names.
p = write(os.path.join(S, "density.toml"), BASE + "\n[materials.armco_iron]\ndensity = 7000\n")
expect_refused("solver --scene with another density than the mesh's", [TOOL["solver"], mesh, "-o", x, "--force",
                                                                       "--scene", p], {3},
               [mesh, "/elements/mass", "density"])
# The solver's mesh checks name the file and the field: an inverted element, a material the scene lacks.
def invert_element(f):
    c = f["elements/connectivity"]
    a = c[()]
    a[0] = a[0][[4, 5, 6, 7, 0, 1, 2, 3]]
    c[...] = a


def unknown_material(f):
    d = f["materials/name"]
    a = d[()]
    a[0] = b"zz"
    d[...] = a


for name, edit, needles in [("mesh_inverted.h5", invert_element, ["/nodes/position", "Jacobian"]),
                            ("mesh_unknown_material.h5", unknown_material, ["/materials", "'zz'"])]:
    p = tampered(mesh, name, edit)
    expect_refused(f"solver: {name}", [TOOL["solver"], p, "-o", x, "--force"], {3}, [p] + needles)
longname = os.path.join(WORK, "n" * 248 + ".h5")
expect_ok("mesher -o <251-character name>", [TOOL["mesher"], good, "-o", longname, "--force", "--quiet"],
          lambda: os.path.exists(longname))
# The solver's temporaries, lock and work folder beside a 251-character name stay within 255 characters.
longrun = os.path.join(WORK, "r" * 248 + ".h5")
expect_ok("solver -o <251-character name>", [TOOL["solver"], mesh, "-o", longrun, "--force", "--quiet"],
          lambda: os.path.exists(longrun))
for f in (longname, longrun):
    if os.path.exists(f):
        os.remove(f)

failed = [r for r in results if not r[1]]
for name, ok, d in results:
    print(("ok   " if ok else "FAIL ") + name + ": " + d)
hostile = len(results) - 6  # less the four pipeline runs and the two long output names (must succeed)
print(f"\n{len(results)} cases ({hostile} hostile inputs), {len(failed)} failed")
sys.exit(1 if failed else 0)
