"""Opens every XDMF file the tools write with ParaView's own XDMF reader and
checks what ParaView sees against the HDF5 files, read with h5py: the point
and cell counts, one field's range per file and the time steps.

Runs under pvpython (Debian's python3-paraview; no display is needed to read):
  pvpython check_paraview.py BUILD_DIR SCENE WORK_DIR
It runs the tiny scene through mesher, solver (with a snapshot in the middle,
so the run is a time series, and particles), fragfind and subgrid, then reads
mesh.xdmf, run.xmf, fragments.xdmf, fragments_particles.xdmf and debris.xdmf.

The reader is "XDMFReader", ParaView's Xdmf2 reader ("XDMF Reader" where
ParaView asks which reader to open a file with). The files say Version="3.0"; the Xdmf3 readers (Xdmf3ReaderS/T)
read them too, with the same counts and times, but give the Polyvertex grids
(particles, debris) points without cells, so ParaView draws nothing for them
in its default representation: the Xdmf2 reader gives one vertex cell per
point, checked here.

The run's snapshot exported to Exodus II (fragfind --export-exodus) is opened
with ParaView's Exodus reader (ExodusIIReader): nodes, elements, the time.
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import ExodusIIReader, XDMFReader

build, scene, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def tool(name, *args):
    subprocess.run([os.path.join(build, name, name), *args, "--force", "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)


def path(name):
    return os.path.join(work, name)


# The tiny scene, with one more snapshot halfway and elements that expand by 0.2%
# converted to particles (the charge's: fragfind selects both parts so that its
# particles are in the fragments file too).
pipelines = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pipelines")
with open(path("scene.toml"), "w") as f:
    subprocess.run(["/usr/bin/python3", os.path.join(pipelines, "scene_with.py"), scene,
                    'solver.output_times=["6 us"]', "fracture.max_volume_ratio=1.002"], check=True, stdout=f)
tool("mesher", path("scene.toml"), "-o", path("mesh.h5"))
tool("solver", path("mesh.h5"), "--scene", path("scene.toml"), "-o", path("run.h5"))
tool("fragfind", path("run.h5"), "-o", path("fragments.h5"), "--parts", "casing", "--parts", "charge")
tool("subgrid", path("fragments.h5"), "-o", path("debris.h5"))

checked = []


def read(xdmf, time=None):
    """What ParaView's reader gives: the data object (fetched) and the reader's time steps."""
    r = XDMFReader(FileNames=[path(xdmf)])
    r.UpdatePipelineInformation()
    steps = list(r.TimestepValues) if r.TimestepValues is not None else []
    if not isinstance(steps, list):
        steps = [steps]
    r.UpdatePipeline(time if time is not None else (steps[-1] if steps else 0.0))
    return servermanager.Fetch(r), steps


def leaves(obj):
    """The data sets of a composite data set, depth first (a plain data set: itself)."""
    if obj.IsA("vtkCompositeDataSet"):
        it = obj.NewIterator()
        it.InitTraversal()
        out = []
        while not it.IsDoneWithTraversal():
            out.append(it.GetCurrentDataObject())
            it.GoToNextItem()
        return out
    return [obj]


def expect_range(arrays, name, values, what):
    a = arrays.GetArray(name)
    assert a is not None, f"{what}: ParaView sees no array '{name}'"
    lo, hi = a.GetRange(0)
    v = np.asarray(values, dtype=float).ravel()
    assert np.isclose(lo, v.min(), rtol=1e-12, atol=0) and np.isclose(hi, v.max(), rtol=1e-12, atol=0), \
        (what, name, (lo, hi), (v.min(), v.max()))


# 1. The mesh: nodes, hexahedra, the part of each element.
with h5py.File(path("mesh.h5"), "r") as h:
    nn, ne, part = h["nodes/position"].shape[0], h["elements/connectivity"].shape[0], h["elements/part"][()]
data, steps = read("mesh.xdmf")
(ds,) = leaves(data)
assert (ds.GetNumberOfPoints(), ds.GetNumberOfCells()) == (nn, ne), (ds.GetNumberOfPoints(), ds.GetNumberOfCells(), nn, ne)
assert ds.GetCellType(0) == 12, ds.GetCellType(0)  # VTK_HEXAHEDRON
expect_range(ds.GetCellData(), "part", part, "mesh.xdmf")
checked.append(f"mesh.xdmf: {nn} points, {ne} hexahedra, part {part.min()}..{part.max()}")

# 2. The run: one time step per snapshot; at each, the mesh (its nodes, its
#    elements, the velocity) and the particles beside it where there are any.
with h5py.File(path("run.h5"), "r") as h:
    snaps = [h["snapshots"][k] for k in sorted(h["snapshots"].keys())]
    times = [s.attrs["time"] for s in snaps]
    assert len(times) >= 2, f"the run has {len(times)} snapshots, expected the one at 6 us and the end"
    nparts = [s["particles/mass"].shape[0] if "particles" in s else 0 for s in snaps]
    assert nparts[-1] > 0, "no particles at the end of the tiny run: the test needs some"
    per_time = []
    for s in snaps:
        nodes = s["nodes/position"].shape[0]
        per_time.append((nodes, s["elements/status"].shape[0], s["nodes/velocity"][()],
                         s["particles/mass"][()] if "particles" in s else None))
for k, t in enumerate(times):
    data, steps = read("run.xmf", t)
    assert np.allclose(steps, times, rtol=1e-12, atol=0), (steps, times)
    sets = leaves(data)
    nodes, elems, vel, pmass = per_time[k]
    mesh = [d for d in sets if d.GetNumberOfCells() == elems and d.GetNumberOfPoints() == nodes]
    assert len(mesh) == 1, (k, [(d.GetNumberOfPoints(), d.GetNumberOfCells()) for d in sets])
    speed = np.linalg.norm(vel, axis=1)
    a = mesh[0].GetPointData().GetArray("velocity")
    assert a is not None, "run.xmf: no velocity"
    assert np.isclose(a.GetRange(-1)[1], speed.max(), rtol=1e-12), (a.GetRange(-1), speed.max())
    if pmass is not None and len(pmass) > 0:
        pts = [d for d in sets if d is not mesh[0]]
        assert len(pts) == 1 and pts[0].GetNumberOfPoints() == pts[0].GetNumberOfCells() == len(pmass), \
            (k, [(d.GetNumberOfPoints(), d.GetNumberOfCells()) for d in pts], len(pmass))
        expect_range(pts[0].GetPointData(), "mass", pmass, f"run.xmf particles at t = {t}")
    else:
        assert len(sets) == 1, (k, len(sets))
checked.append(f"run.xmf: {len(times)} time steps {times}, mesh at each, particles {nparts}")

# 3. The fragments: the elements coloured by fragment id; the particles beside.
with h5py.File(path("fragments.h5"), "r") as h:
    ef = h["element_fragment"][()]
    gn, ge = h["geometry/nodes/position"].shape[0], h["geometry/elements/connectivity"].shape[0]
    fpm = h["particles/mass"][()]
    ft = h.attrs["time"]
data, steps = read("fragments.xdmf")
(ds,) = leaves(data)
assert (ds.GetNumberOfPoints(), ds.GetNumberOfCells()) == (gn, ge)
expect_range(ds.GetCellData(), "fragment", ef, "fragments.xdmf")
assert len(steps) <= 1 and (not steps or np.isclose(steps[0], ft, rtol=1e-12)), (steps, ft)
data, _ = read("fragments_particles.xdmf")
(ds,) = leaves(data)
assert ds.GetNumberOfPoints() == ds.GetNumberOfCells() == len(fpm), (ds.GetNumberOfPoints(), len(fpm))
expect_range(ds.GetPointData(), "mass", fpm, "fragments_particles.xdmf")
checked.append(f"fragments.xdmf: {gn} points, {ge} cells, fragment {ef.min()}..{ef.max()}; "
               f"fragments_particles.xdmf: {len(fpm)} points")

# 4. The debris: every piece a point, with its mass.
with h5py.File(path("debris.h5"), "r") as h:
    dm = h["debris/mass"][()]
data, _ = read("debris.xdmf")
(ds,) = leaves(data)
assert ds.GetNumberOfPoints() == ds.GetNumberOfCells() == len(dm), (ds.GetNumberOfPoints(), len(dm))
expect_range(ds.GetPointData(), "mass", dm, "debris.xdmf")
checked.append(f"debris.xdmf: {len(dm)} points")

# 5. The last snapshot exported to Exodus II, through ParaView's Exodus reader.
tool("fragfind", path("run.h5"), "--export-exodus", path("run.exo"))
r = ExodusIIReader(FileName=path("run.exo"))
r.UpdatePipelineInformation()
assert np.allclose(list(r.TimestepValues) if hasattr(r.TimestepValues, "__len__") else [r.TimestepValues],
                   [times[-1]], rtol=1e-12), r.TimestepValues
r.UpdatePipeline(times[-1])
sets = [d for d in leaves(servermanager.Fetch(r)) if d is not None and d.GetNumberOfCells() > 0]
assert sum(d.GetNumberOfCells() for d in sets) == per_time[-1][1], [d.GetNumberOfCells() for d in sets]
assert len(sets) == len(np.unique(part)), len(sets)  # one block per part
checked.append(f"run.exo (ExodusIIReader): {len(sets)} blocks, {per_time[-1][1]} elements at t = {times[-1]}")

# 6. A split mesh (cracks along faces): the default scene (faces mode) to 60 us, a
#    snapshot at 40 us. Its nodes split as the cracks open, so each snapshot has its
#    own node count, and the fragments file its own nodes and connectivity.
split = os.path.join(work, "split")
os.makedirs(split)
with open(os.path.join(split, "scene.toml"), "w") as f:
    subprocess.run(["/usr/bin/python3", os.path.join(pipelines, "scene_with.py"),
                    os.path.join(os.path.dirname(os.path.abspath(scene)), "default.toml"),
                    'fracture.mode="faces"', 'solver.end_time="60 us"', 'solver.output_times=["40 us"]'],
                   check=True, stdout=f)
sp = lambda name: os.path.join("split", name)  # noqa: E731
tool("mesher", path(sp("scene.toml")), "-o", path(sp("mesh.h5")))
tool("solver", path(sp("mesh.h5")), "--scene", path(sp("scene.toml")), "-o", path(sp("run.h5")))
tool("fragfind", path(sp("run.h5")), "-o", path(sp("fragments.h5")))
with h5py.File(path(sp("mesh.h5")), "r") as h:
    nn0 = h["nodes/position"].shape[0]
with h5py.File(path(sp("run.h5")), "r") as h:
    snaps = [h["snapshots"][k] for k in sorted(h["snapshots"].keys())]
    split_times = [s.attrs["time"] for s in snaps]
    split_nodes = [s["nodes/position"].shape[0] for s in snaps]
    split_elems = [s["elements/status"].shape[0] for s in snaps]
assert split_nodes[-1] > nn0, f"no node split by 60 us ({split_nodes} nodes, the mesh {nn0}): the test needs some"
_, split_steps = read(sp("run.xmf"))
assert np.allclose(split_steps, split_times, rtol=1e-12, atol=0), (split_steps, split_times)
for k, t in enumerate(split_steps):  # the reader's own times (the file's "6e-05", not 5.9999999999999995e-05)
    data, _ = read(sp("run.xmf"), t)
    mesh = [d for d in leaves(data) if d.GetNumberOfCells() == split_elems[k]]
    assert len(mesh) == 1 and mesh[0].GetNumberOfPoints() == split_nodes[k], \
        (k, [(d.GetNumberOfPoints(), d.GetNumberOfCells()) for d in leaves(data)], split_nodes[k])
with h5py.File(path(sp("fragments.h5")), "r") as h:
    ef = h["element_fragment"][()]
    gn, ge = h["geometry/nodes/position"].shape[0], h["geometry/elements/connectivity"].shape[0]
    conn_max = int(h["geometry/elements/connectivity"][()].max())
assert gn == split_nodes[-1] and conn_max < gn, (gn, split_nodes[-1], conn_max)
data, _ = read(sp("fragments.xdmf"))
(ds,) = leaves(data)
assert (ds.GetNumberOfPoints(), ds.GetNumberOfCells()) == (gn, ge), (ds.GetNumberOfPoints(), ds.GetNumberOfCells(), gn, ge)
expect_range(ds.GetCellData(), "fragment", ef, "split fragments.xdmf")
checked.append(f"split mesh (faces mode): run.xmf nodes {split_nodes} at {split_times} (mesh {nn0}); "
               f"fragments.xdmf {gn} points, {ge} cells, fragment {ef.min()}..{ef.max()}")

print("ParaView read:\n  " + "\n  ".join(checked))
