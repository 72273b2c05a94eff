#!/usr/bin/env python3
"""Data integrity (issue #16): a flipped byte in an input never changes an output silently.

The tools write every dataset chunked with a Fletcher32 checksum and files
in the v1.10 format (checksummed superblock and object headers), and report
a checksum failure as a bad input naming the file. Here single bytes are
flipped in files the tools wrote (in the raw data of every dataset, and at
spread positions through the whole file, metadata included), and the tool
that reads each file is run on it: every flip must either be refused (a
non-zero exit, never a crash or a hang, with a message naming the file) or
leave the output as it is from the intact file (every dataset and
attribute outside /provenance, which records the input's checksum).

Usage: check_byte_flips.py BUILD_DIR WORK_DIR
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from small_scene import BASE  # noqa: E402

BUILD, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
TOOL = {t: os.path.join(BUILD, t, t) for t in ("mesher", "solver", "fragfind", "subgrid", "stats")}
SPREAD = 12  # positions spread over each whole file
DATA = 24    # datasets (evenly chosen) with a byte flipped in their stored data
CRASH = {134, 136, 137, 139, -6, -9, -11}


def run(args, timeout=60):
    try:
        p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout, text=True,
                           errors="replace")
        return p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        return "timeout", ""


def value(v):
    a = np.asarray(v)
    return repr(a.tolist()).encode() if a.dtype.kind == "O" else a.tobytes()  # strings of any kind by value


def content(path):
    """Every dataset and attribute of an HDF5 file outside /provenance, as comparable values."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if name == "provenance" or name.startswith("provenance/"):
                return
            for k, v in obj.attrs.items():
                out[f"{name}@{k}"] = value(v)
            if isinstance(obj, h5py.Dataset):
                out[name] = value(obj[()])
        for k, v in f.attrs.items():
            out[f"@{k}"] = value(v)
        f.visititems(visit)
    return out


def data_positions(path):
    """One byte in the middle of the stored data of every dataset (its first chunk)."""
    pos = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or obj.size == 0:
                return
            if obj.chunks is not None:
                if obj.id.get_num_chunks() == 0:
                    return
                info = obj.id.get_chunk_info(0)
                off, size = info.byte_offset, info.size
            else:
                off, size = obj.id.get_offset(), obj.id.get_storage_size()
            if off is not None and size:
                pos.append((name, off + size // 2))
        f.visititems(visit)
    return pos


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
scene = os.path.join(WORK, "scene.toml")
with open(scene, "w") as f:
    f.write(BASE)
files = {"mesh": os.path.join(WORK, "mesh.h5"), "run": os.path.join(WORK, "run.h5"),
         "fragments": os.path.join(WORK, "fragments.h5")}
for args in ([TOOL["mesher"], scene, "-o", files["mesh"]], [TOOL["solver"], files["mesh"], "-o", files["run"]],
             [TOOL["fragfind"], files["run"], "-o", files["fragments"]]):
    rc, err = run(args + ["--quiet"])
    if rc != 0:
        print("FAIL pipeline:", args, rc, err)
        sys.exit(1)

# Each input with the tool that reads it (the cheapest reader of each file).
CASES = [("fragments", ["subgrid"], ["--power-law-exponent", "1.8"]),
         ("run", ["fragfind"], []),
         ("mesh", ["solver"], [])]
results = []
for key, (tool,), extra in CASES:
    src = files[key]
    bad = os.path.join(WORK, f"flip_{key}.h5")  # the intact file first, under the name the flipped ones take
    out = os.path.join(WORK, f"flip_{key}_out.h5")
    shutil.copy(src, bad)
    rc, err = run([TOOL[tool], bad, "-o", out, "--quiet", "--force"] + extra)
    if rc != 0:
        print(f"FAIL {tool} on the intact {src}: rc={rc} {err}")
        sys.exit(1)
    ref = content(out)
    size = os.path.getsize(src)
    data = data_positions(src)
    if len(data) > DATA:
        data = [data[i] for i in np.linspace(0, len(data) - 1, DATA).astype(int)]
    flips = [(f"data of {n}", p) for n, p in data]
    flips += [(f"byte {p} of {size}", p) for p in np.linspace(0, size - 1, SPREAD).astype(int)]
    for what, p in flips:
        shutil.copy(src, bad)
        with open(bad, "r+b") as fh:
            fh.seek(int(p))
            b = fh.read(1)
            fh.seek(int(p))
            fh.write(bytes([b[0] ^ 0xFF]))
        if os.path.exists(out):
            os.remove(out)
        rc, err = run([TOOL[tool], bad, "-o", out, "--quiet", "--force"] + extra)
        if rc == 0:
            same = content(out) == ref
            ok, how = same, "accepted, output identical" if same else "accepted, OUTPUT CHANGED"
        else:
            ok = rc not in CRASH and rc != "timeout" and bad in err and not os.path.exists(out)
            how = f"refused, exit {rc}" + ("" if ok else f": {err.strip()[-300:]}")
        results.append((f"{tool} on {key}.h5, {what}", ok, how, rc == 0))

failed = [r for r in results if not r[1]]
for name, ok, how, _ in results:
    print(("ok   " if ok else "FAIL ") + f"{name}: {how}")
refused = sum(1 for r in results if not r[3])
print(f"\n{len(results)} byte flips: {refused} refused naming the file, {len(results) - refused} accepted with "
      f"the output unchanged; {len(failed)} failed")
sys.exit(1 if failed else 0)
