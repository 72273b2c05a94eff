"""Runs `make -C pipelines demo` on a scene and checks what each stage handed on:
schemas, the run record chain, the mass of the debris parts through mesh, run,
fragments, debris and stats, and that a second make reruns nothing.
Usage: check_demo.py PIPELINES_DIR BUILD_DIR SCENE WORK_DIR"""
import os
import shutil
import subprocess
import sys

import h5py

pipelines, build, scene, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
make = ["make", "-C", pipelines, "demo", f"SCENE={scene}", f"BUILD={build}", f"WORK={work}"]
subprocess.run(make, check=True)

expect = {"mesh.h5": "frag.mesh", "run.h5": "frag.run", "fragments.h5": "frag.fragments", "debris.h5": "frag.debris"}
for name, schema in expect.items():
    path = os.path.join(work, name)
    assert os.path.exists(path), f"{path} missing"
    with h5py.File(path, "r") as f:
        found = f.attrs["schema"]
        found = found.decode() if isinstance(found, bytes) else found  # strings are fixed-length (bytes in h5py)
        assert found == schema, (name, found)
        assert "provenance" in f and f["provenance"].attrs["scene_text"], f"{name}: no run record"
# The picture of the fragments (ParaView), with what it was made from in its text chunks.
with open(os.path.join(work, "fragments.png"), "rb") as f:
    png = f.read()
assert png[:8] == b"\x89PNG\r\n\x1a\n", "fragments.png is not a PNG"
assert b"tEXtSource" in png and b"fragments.h5" in png, "fragments.png does not say what it was made from"
for plot in ("summary.txt",):
    assert os.path.exists(os.path.join(work, "stats", plot)), plot
pngs = [p for p in os.listdir(os.path.join(work, "stats")) if p.endswith(".png")]
assert pngs, "stats wrote no PNG"
for p in pngs:
    with open(os.path.join(work, "stats", p), "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", p

# Mass of the debris parts: mesh = fragments + particles = debris (the sector as modelled).
with h5py.File(os.path.join(work, "mesh.h5"), "r") as m:
    debris_parts = [i for i, d in enumerate(m["parts/debris"][()]) if d]
    part = m["elements/part"][()]
    mass = m["elements/mass"][()]
    m_mesh = sum(mass[part == i].sum() for i in debris_parts)
with h5py.File(os.path.join(work, "fragments.h5"), "r") as f:
    m_frag = f["fragments/mass"][()].sum() + (f["particles/mass"][()].sum() if "particles/mass" in f else 0.0)
with h5py.File(os.path.join(work, "debris.h5"), "r") as d:
    m_debris = d["debris/mass"][()].sum()
assert abs(m_frag / m_mesh - 1) < 1e-12, (m_frag, m_mesh)
assert abs(m_debris / m_mesh - 1) < 1e-12, (m_debris, m_mesh)

# Nothing reruns when nothing changed.
second = subprocess.run(make, check=True, capture_output=True, text=True).stdout
assert "render_fragments.py" not in second, f"the picture was made again on an unchanged scene:\n{second}"
for tool in ("mesher", "solver", "fragfind", "subgrid", "stats"):
    assert f"/{tool}/{tool} " not in second, f"{tool} ran again on an unchanged scene:\n{second}"
# Editing [subgrid] reruns subgrid and stats, nothing else.
variant = os.path.join(work, "variant.toml")
with open(variant, "w") as f:
    subprocess.run(["/usr/bin/python3", os.path.join(pipelines, "scene_with.py"), scene,
                    'subgrid.fracture_toughness="50 MPa m^1/2"'], check=True, stdout=f)
third = subprocess.run(make[:-3] + [f"SCENE={variant}", f"BUILD={build}", f"WORK={work}"],
                       check=True, capture_output=True, text=True).stdout
ran = {t for t in ("mesher", "solver", "fragfind", "subgrid", "stats") if f"/{t}/{t} " in third}
assert ran == {"subgrid", "stats"}, f"after editing [subgrid], these ran: {sorted(ran)}\n{third}"
# Reprocessing the run with the scene it records: fragfind, subgrid and stats
# again into reprocess/, the solver not at all.
fourth = subprocess.run(make[:3] + ["reprocess", f"RUN={os.path.join(work, 'run.h5')}", f"BUILD={build}"],
                        check=True, capture_output=True, text=True).stdout
ran = {t for t in ("mesher", "solver", "fragfind", "subgrid", "stats") if f"/{t}/{t} " in fourth}
assert ran == {"fragfind", "subgrid", "stats"}, f"reprocess ran: {sorted(ran)}\n{fourth}"
with open(os.path.join(work, "reprocess", "recorded_scene.toml")) as f:
    assert "[scene]" in f.read(), "the recorded scene was not extracted from the run"
assert os.path.exists(os.path.join(work, "reprocess", "stats", "summary.txt"))
print(f"demo: every stage ran; debris mass {m_mesh:.6g} kg kept through fragments and debris; a second make ran nothing; editing [subgrid] reran subgrid and stats only")
