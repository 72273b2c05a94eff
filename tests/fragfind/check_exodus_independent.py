"""fragfind on an Exodus II file written by an independent writer, whose
fragments are known by construction.

meshio (Debian's python3-meshio 7.0) was the writer tried first: its Exodus
writer writes no element variables (it drops cell_data), and it stores the
nodal variables one per netCDF variable (vals_nod_var1, ...) beside a single
`coord` array without the file_size attribute, a mix that libexodus 6.02
does not read (it answers "could not find nodal variables"). The file is
therefore written here with the netCDF4 module (python3-netcdf4) alone,
following the Exodus II layout (the "large model": coordx/coordy/coordz,
vals_nod_var<k>, vals_elem_var<v>eb<b>), and meshio then checks that it
reads it (points, blocks, nodal variables) as an Exodus II file.

The block: 6 x 2 x 2 hexahedra of edge h. Block "steel" (id 10, rho 7850)
holds the columns i = 0, 1, 2, block "alu" (id 20, rho 2700) the columns
i = 3, 4, 5; the column i = 2 has DAMAGE = 1 (failed), the others 0.25.
Expected: 2 fragments, steel's 8 elements (8 x 7850 h^3, the heavier, id 0)
and alu's 12 (12 x 2700 h^3); nodes at x <= 2h move at 100 m/s, the others
at 300 m/s; every node is displaced by (d, 0, 0). Masses come from DENSITY x
volume (no MASS variable).
subgrid and stats then run on the fragments as on a run's (with --scene: an
Exodus II file carries no scene).
Usage: check_exodus_independent.py FRAGFIND SUBGRID STATS SCENE WORK_DIR"""
import os
import shutil
import subprocess
import sys

import h5py
import meshio
import netCDF4
import numpy as np


def as_str(a):
    """An HDF5 string attribute as str (the tools write fixed-length strings, which h5py returns as bytes)."""
    return a.decode() if isinstance(a, bytes) else str(a)

fragfind, subgrid, stats, scene, work = sys.argv[1:6]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
exo = os.path.join(work, "blocks.exo")

nx, ny, nz, h, d = 6, 2, 2, 1e-2, 1e-3
rho = {"steel": 7850.0, "alu": 2700.0}


def node(i, j, k):
    return i + (nx + 1) * (j + (ny + 1) * k)


pts = np.array([[i * h, j * h, k * h] for k in range(nz + 1) for j in range(ny + 1) for i in range(nx + 1)])
blocks = {"steel": [], "alu": []}
damage = {"steel": [], "alu": []}
for k in range(nz):
    for j in range(ny):
        for i in range(nx):
            c = [node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k),
                 node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)]
            b = "steel" if i <= 2 else "alu"
            blocks[b].append(c)
            damage[b].append(1.0 if i == 2 else 0.25)
velx = np.where(pts[:, 0] <= 2 * h + 1e-12, 100.0, 300.0)
zero = np.zeros(len(pts))
nodal = {"DISPX": np.full(len(pts), d), "DISPY": zero, "DISPZ": zero, "VELX": velx, "VELY": zero, "VELZ": zero}
names = ["steel", "alu"]
elemvars = {"DAMAGE": [damage[b] for b in names], "DENSITY": [[rho[b]] * len(blocks[b]) for b in names]}

with netCDF4.Dataset(exo, "w", format="NETCDF3_64BIT_OFFSET") as nc:
    nc.title = "two blocks of hexahedra split by a failed column (fragsim test)"
    nc.api_version = np.float32(5.1)
    nc.version = np.float32(5.1)
    nc.floating_point_word_size = np.int32(8)
    nc.file_size = np.int32(1)
    nc.maximum_name_length = np.int32(32)
    for dim, n in [("len_string", 33), ("len_line", 81), ("four", 4), ("len_name", 33), ("time_step", None),
                   ("num_dim", 3), ("num_nodes", len(pts)), ("num_elem", sum(len(blocks[b]) for b in names)),
                   ("num_el_blk", 2), ("num_nod_var", len(nodal)), ("num_elem_var", len(elemvars))]:
        nc.createDimension(dim, n)

    def text(var, dims, values):
        v = nc.createVariable(var, "S1", dims)
        v[:] = netCDF4.stringtochar(np.array(values, dtype="S33"))

    nc.createVariable("time_whole", "f8", ("time_step",))[:] = [2.5e-4]
    nc.createVariable("eb_status", "i4", ("num_el_blk",))[:] = [1, 1]
    prop = nc.createVariable("eb_prop1", "i4", ("num_el_blk",))
    prop.setncattr("name", "ID")
    prop[:] = [10, 20]
    text("eb_names", ("num_el_blk", "len_name"), names)
    for c, axis in enumerate("xyz"):
        nc.createVariable(f"coord{axis}", "f8", ("num_nodes",))[:] = pts[:, c]
    text("coor_names", ("num_dim", "len_name"), ["X", "Y", "Z"])
    for b, name in enumerate(names, start=1):
        nc.createDimension(f"num_el_in_blk{b}", len(blocks[name]))
        nc.createDimension(f"num_nod_per_el{b}", 8)
        con = nc.createVariable(f"connect{b}", "i4", (f"num_el_in_blk{b}", f"num_nod_per_el{b}"))
        con.elem_type = "HEX8"
        con[:] = np.array(blocks[name]) + 1  # 1-based
    text("name_nod_var", ("num_nod_var", "len_name"), list(nodal))
    for k, vals in enumerate(nodal.values(), start=1):
        nc.createVariable(f"vals_nod_var{k}", "f8", ("time_step", "num_nodes"))[0, :] = vals
    text("name_elem_var", ("num_elem_var", "len_name"), list(elemvars))
    nc.createVariable("elem_var_tab", "i4", ("num_el_blk", "num_elem_var"))[:] = np.ones((2, len(elemvars)))
    for v, per_block in enumerate(elemvars.values(), start=1):
        for b, vals in enumerate(per_block, start=1):
            nc.createVariable(f"vals_elem_var{v}eb{b}", "f8", ("time_step", f"num_el_in_blk{b}"))[0, :] = vals

# meshio reads it as Exodus II: the points, the two hexahedron blocks, the variables.
m = meshio.read(exo)
assert m.points.shape == pts.shape and np.array_equal(m.points, pts)
assert [c.data.shape for c in m.cells] == [(8 + 4, 8), (12, 8)] and all(c.type == "hexahedron" for c in m.cells)
assert np.array_equal(m.point_data["VEL"][:, 0], velx)  # meshio joins VELX, VELY, VELZ
assert np.array_equal(np.concatenate(m.cell_data["DAMAGE"]), np.concatenate(elemvars["DAMAGE"]))


def run(*args):
    return subprocess.run([fragfind, *args, "--quiet"], capture_output=True, text=True)


out = os.path.join(work, "fragments.h5")
r = run(exo, "-o", out)
assert r.returncode == 0, r.stderr
with h5py.File(out, "r") as f:
    assert as_str(f.attrs["schema"]) == "frag.fragments"
    fr = f["fragments"]
    m = fr["mass"][()]
    assert len(m) == 2, m
    v = h ** 3
    assert np.allclose(m, [8 * rho["steel"] * v, 12 * rho["alu"] * v], rtol=1e-12, atol=0), m
    assert list(fr["n_elements"][()]) == [8, 12]
    assert np.allclose(fr["velocity"][()], [[100, 0, 0], [300, 0, 0]], rtol=1e-12, atol=1e-9), fr["velocity"][()]
    assert np.allclose(fr["center"][()], [[h + d, h, h], [4.5 * h + d, h, h]], rtol=1e-12, atol=1e-15), fr["center"][()]
    assert np.isclose(f.attrs["broken_element_mass"], 4 * rho["steel"] * v, rtol=1e-12)
    assert list(f["selection"].asstr()[()]) == ["steel", "alu"]
    opts = as_str(f["provenance"].attrs["options"])
    assert "exodus-damage = DAMAGE" in opts and "DENSITY x volume" in opts, opts
    assert f["provenance/inputs/0"].attrs["sha256"]

# A lower threshold breaks every element (all damage >= 0.25): no fragment.
r = run(exo, "-o", os.path.join(work, "none.h5"), "--damage-threshold", "0.25")
assert r.returncode == 0, r.stderr
with h5py.File(os.path.join(work, "none.h5"), "r") as f:
    assert f["fragments"].attrs["count"] == 0

# subgrid and stats take the fragments as they are (no particles: nothing to split).
debris = os.path.join(work, "debris.h5")
r = subprocess.run([subgrid, out, "--scene", scene, "-o", debris, "--quiet"], capture_output=True, text=True)
assert r.returncode == 0, r.stderr
with h5py.File(debris, "r") as f:
    assert np.array_equal(f["debris/mass"][()], m)
r = subprocess.run([stats, out, debris, "--scene", scene, "-o", os.path.join(work, "stats"), "--quiet"],
                   capture_output=True, text=True)
assert r.returncode == 0, r.stderr
assert os.path.exists(os.path.join(work, "stats", "summary.txt"))

# Bad input: exit 3, the message names the file and the variable; no output left.
partial = os.path.join(work, "partial.exo")  # DAMAGE not defined on block 20 (the truth table says so)
shutil.copy(exo, partial)
with netCDF4.Dataset(partial, "a") as nc:
    nc.variables["elem_var_tab"][1, 0] = 0
other = os.path.join(work, "other_type.exo")  # block 20 declared of another element type
shutil.copy(exo, other)
with netCDF4.Dataset(other, "a") as nc:
    nc.variables["connect2"].elem_type = "SPHERE"
for args, words in [((partial,), ["partial.exo", "DAMAGE", "block 20"]),
                    ((other,), ["other_type.exo", "block 20", "SPHERE"]),
                    ((exo, "--exodus-damage", "EQPS"), ["blocks.exo", "EQPS"]),
                    ((exo, "--exodus-velocity", "VX,VY,VZ"), ["blocks.exo", "VX"]),
                    ((exo, "--exodus-mass", "ELMASS"), ["blocks.exo", "ELMASS"]),
                    ((exo, "--step", "2"), ["blocks.exo", "time step 2"]),
                    ((os.path.join(work, "missing.exo"),), ["missing.exo"])]:
    bad = os.path.join(work, "bad.h5")
    r = run(*args, "-o", bad)
    assert r.returncode == 3, (args, r.returncode, r.stderr)
    for w in words:
        assert w in r.stderr, (args, w, r.stderr)
    assert not os.path.exists(bad), args
print("fragfind read the netCDF4-written Exodus II file: 2 fragments of 8 and 12 elements with the masses, velocities and "
      "centres built in; errors name the file and the variable (exit 3)")
