"""Reads the mesher's XDMF file back with meshio (an independent reader) and checks
the counts against the HDF5 file read with h5py. Usage: check_xdmf.py MESHER SCENE WORKDIR"""
import os
import subprocess
import sys

import h5py
import meshio

mesher, scene, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
out = os.path.join(work, "mesh.h5")
subprocess.run([mesher, scene, "-o", out, "--force", "--quiet"], check=True, stdout=subprocess.DEVNULL)
with h5py.File(out, "r") as f:
    n_nodes = f["nodes/position"].shape[0]
    n_elems = f["elements/connectivity"].shape[0]
    parts = f["elements/part"][()]
m = meshio.read(os.path.join(work, "mesh.xdmf"))
assert m.points.shape == (n_nodes, 3), (m.points.shape, n_nodes)
cells = [c for c in m.cells if c.type == "hexahedron"]
assert len(cells) == 1 and cells[0].data.shape == (n_elems, 8), [(c.type, c.data.shape) for c in m.cells]
assert "part" in m.cell_data, list(m.cell_data)
assert (m.cell_data["part"][0].ravel() == parts).all()
print(f"meshio read {n_nodes} points and {n_elems} hexahedra with their parts")
