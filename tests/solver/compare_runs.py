#!/usr/bin/env python3
"""Compares two run files dataset by dataset, bit for bit (issue #18: a
distributed run against the one-process run of the same mesh and scene).

Usage: compare_runs.py A.h5 B.h5

Every dataset of either file must be in both, with the same shape, type and
values bit for bit (numeric datasets compared as their bytes, so that NaN,
which marks the contact springs not in contact, equals NaN, and -0 is not
+0), and every attribute the
same, except the provenance: the /provenance group (wall times, dates, the
command line, thread and rank counts) and the root attributes that name
the run (its command line, time). Exit 0 when equal, 1 with the differences
listed otherwise.
"""
import sys

import h5py
import numpy as np

# The provenance of a run: who ran it, when, how long, on how many threads/ranks.
SKIP_GROUPS = ("provenance",)


def walk(f):
    items = {}

    def visit(name, obj):
        if name.split("/")[0] in SKIP_GROUPS:
            return
        items[name] = obj

    f.visititems(visit)
    return items


def bits(v):
    """Numeric values as unsigned integers of their width (bitwise comparison)."""
    v = np.asarray(v)
    if v.dtype.kind in "fciub" and v.dtype.itemsize in (1, 2, 4, 8):
        return v.view("u%d" % v.dtype.itemsize)
    return v


def same_values(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fciub":
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    return np.array_equal(a, b)


def same_attrs(a, b):
    ka, kb = set(a.attrs.keys()), set(b.attrs.keys())
    if ka != kb:
        return "attributes differ: %s" % sorted(ka ^ kb)
    for k in ka:
        va, vb = a.attrs[k], b.attrs[k]
        if isinstance(va, np.ndarray) or isinstance(vb, np.ndarray):
            if not np.array_equal(np.asarray(va), np.asarray(vb)):
                return "attribute %s differs" % k
        elif va != vb:
            return "attribute %s differs: %r, %r" % (k, va, vb)
    return None


def main():
    if len(sys.argv) != 3 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) == 2 else 2
    problems = []
    with h5py.File(sys.argv[1], "r") as fa, h5py.File(sys.argv[2], "r") as fb:
        ia, ib = walk(fa), walk(fb)
        for name in sorted(set(ia) ^ set(ib)):
            problems.append("%s: only in %s" % (name, sys.argv[1] if name in ia else sys.argv[2]))
        ndata = 0
        for name in sorted(set(ia) & set(ib)):
            a, b = ia[name], ib[name]
            if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
                problems.append("%s: a dataset in one file, a group in the other" % name)
                continue
            d = same_attrs(a, b)
            if d:
                problems.append("%s: %s" % (name, d))
            if isinstance(a, h5py.Dataset):
                ndata += 1
                if a.shape != b.shape or a.dtype != b.dtype:
                    problems.append("%s: shape/type %s %s vs %s %s" % (name, a.shape, a.dtype, b.shape, b.dtype))
                    continue
                va, vb = a[()], b[()]
                if not same_values(va, vb):
                    n = int(np.count_nonzero(bits(va) != bits(vb))) if va.shape else 1
                    problems.append("%s: %d values differ" % (name, n))
        root = [k for k in set(fa.attrs.keys()) | set(fb.attrs.keys())]
        for k in root:
            if k not in fa.attrs or k not in fb.attrs:
                problems.append("root attribute %s only in one file" % k)
            elif not np.array_equal(np.asarray(fa.attrs[k]), np.asarray(fb.attrs[k])):
                problems.append("root attribute %s differs" % k)
    for p in problems:
        print("differs: " + p)
    print("%s vs %s: %d datasets compared, %d differences" % (sys.argv[1], sys.argv[2], ndata, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
