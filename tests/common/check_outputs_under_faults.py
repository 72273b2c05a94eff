#!/usr/bin/env python3
"""Outputs under concurrency and faults (issue #16, "Outputs under concurrency and faults").

Each case runs one of the five tools on the small scene of check_hostile_inputs.py
and expects:

- lock: while another process holds an output's lock (the test process, a
  second run of the tool), a run on that output, --force or not, exits 5
  naming the output and leaves every existing output and its work folder as
  they were; a lock whose holder was killed is free again.
- write errors: under a file-size limit (`ulimit -f`, the tools ignore
  SIGXFSZ) a run exits 5 (never a kill, a crash or 0) naming its output;
  nothing is left under the final names, no temporary beside them, and an
  older output that --force would have replaced is intact. A summary
  printed to a full stdout (/dev/full) is exit 5 too.
- stats --force over a complete folder, when the plotting step fails (a
  gnuplot that exits 1): exit 5 and the old folder intact.

Usage: check_outputs_under_faults.py BUILD_DIR WORK_DIR
"""
import fcntl
import os
import resource
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from small_scene import BASE  # noqa: E402

BUILD, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
TOOL = {t: os.path.join(BUILD, t, t) for t in ("mesher", "solver", "fragfind", "subgrid", "stats")}
TIMEOUT = 60
CRASH = {134, 136, 137, 139, -6, -9, -11, -25, 153}  # abort, FPE, kill, segfault, SIGXFSZ

results = []  # (class, name, ok, detail)


def run(args, fsize=None, stdout=subprocess.PIPE, env=None, timeout=TIMEOUT):
    def limit():
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
    try:
        p = subprocess.run(args, stdout=stdout, stderr=subprocess.PIPE, timeout=timeout, text=True,
                           errors="replace", preexec_fn=limit, env=env)
        return p.returncode, (p.stdout or "") + p.stderr
    except subprocess.TimeoutExpired:
        return "timeout", ""


def record(cls, name, ok, detail):
    results.append((cls, name, ok, detail))


def snapshot_of(paths):
    """Bytes of every file under `paths` (files or folders), for 'left as it was'."""
    out = {}
    for p in paths:
        if os.path.isdir(p):
            for root, _, files in os.walk(p):
                for f in files:
                    q = os.path.join(root, f)
                    with open(q, "rb") as fh:
                        out[q] = fh.read()
        elif os.path.exists(p):
            with open(p, "rb") as fh:
                out[p] = fh.read()
        else:
            out[p] = None
    return out


def leftovers(folder, stem):
    """Temporaries beside an output: NAME.tmp.PID (and the lock of a run that ended)."""
    return sorted(f for f in os.listdir(folder) if f.startswith(stem) and (".tmp." in f or f.endswith(".lock")))


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
scene = write(os.path.join(WORK, "scene.toml"), BASE)
plain_scene = write(os.path.join(WORK, "scene_noplots.toml"), BASE + '\n[stats]\nplot_formats = []\n')
G = os.path.join(WORK, "good")
os.makedirs(G)
good = {"mesher": os.path.join(G, "mesh.h5"), "solver": os.path.join(G, "run.h5"),
        "fragfind": os.path.join(G, "fragments.h5"), "subgrid": os.path.join(G, "debris.h5"),
        "stats": os.path.join(G, "stats")}
SUB = ["--power-law-exponent", "1.8"]


def args_for(tool, out, scene_path=None):
    """The command of `tool` writing `out` from the good files of the stage before."""
    inp = {"mesher": scene, "solver": good["mesher"], "fragfind": good["solver"], "subgrid": good["fragfind"],
           "stats": good["fragfind"]}[tool]
    a = [TOOL[tool], inp, "-o", out, "--quiet"]
    if tool == "subgrid":
        a += SUB
    if tool == "stats":
        a += ["--scene", scene_path or plain_scene]
    return a


for tool in ("mesher", "solver", "fragfind", "subgrid", "stats"):
    rc, out = run(args_for(tool, good[tool]))
    if rc != 0:
        print(f"FAIL pipeline {tool}: rc={rc}\n{out}")
        sys.exit(1)
inputs_before = snapshot_of([scene] + [good[t] for t in ("mesher", "solver", "fragfind")])


def side_files(tool, out):
    base = out[:-3] if out.endswith(".h5") else out
    return {"mesher": [base + ".xdmf"], "solver": [base + ".xmf", out + ".work"],
            "fragfind": [base + ".xdmf", base + "_particles.xdmf"]}.get(tool, [])


# ---- 1. The lock: a second run on a locked output is refused (exit 5), --force or not.
L = os.path.join(WORK, "lock")
os.makedirs(L)
for tool in ("mesher", "solver", "fragfind", "subgrid", "stats"):
    out = os.path.join(L, os.path.basename(good[tool]))
    rc, msg = run(args_for(tool, out))  # an existing, complete output
    if tool == "solver":
        os.makedirs(out + ".work", exist_ok=True)
        write(os.path.join(out + ".work", "marker"), "a work folder")
    before = snapshot_of([out] + side_files(tool, out))
    fd = os.open(out + ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    for extra in ([], ["--force"]) + ((["--restart"],) if tool == "solver" else ()):
        rc, msg = run(args_for(tool, out) + extra)
        ok = rc == 5 and out in msg and "in use" in msg and snapshot_of([out] + side_files(tool, out)) == before \
            and os.path.exists(out + ".lock") and not [f for f in os.listdir(L) if ".tmp." in f]
        record("lock", f"{tool} {' '.join(extra)} on a locked output", ok,
               f"rc={rc}" + ("" if ok else "\n      " + msg.strip()[-500:]))
    os.close(fd)  # released: the next run goes on
    rc, msg = run(args_for(tool, out) + ["--force"])
    ok = rc == 0 and not os.path.exists(out + ".lock")
    record("lock", f"{tool} --force once the lock is released", ok, f"rc={rc}" + ("" if ok else "\n      " + msg[-500:]))

# A holder killed with SIGKILL: the kernel releases its lock; the lock file it leaves is no obstacle.
out = os.path.join(L, "killed.h5")
holder = subprocess.Popen([sys.executable, "-c", "import fcntl, os, sys, time\n"
                           "fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT, 0o644)\n"
                           "fcntl.flock(fd, fcntl.LOCK_EX)\nprint('held', flush=True)\ntime.sleep(600)\n",
                           out + ".lock"], stdout=subprocess.PIPE, text=True)
holder.stdout.readline()
rc1, msg1 = run(args_for("mesher", out))
refused_cleanly = rc1 == 5 and out in msg1 and not os.path.exists(out)
holder.send_signal(signal.SIGKILL)
holder.wait()
rc2, msg2 = run(args_for("mesher", out))
ok = refused_cleanly and rc2 == 0 and os.path.exists(out)
record("lock", "mesher: refused while a child holds the lock, free once the child is killed", ok,
       f"rc={rc1}, then {rc2}" + ("" if ok else "\n      " + (msg1 + msg2)[-500:]))

# Two solvers on one output: the second (--force) is refused while the first runs; the first's file is its own.
long_scene = write(os.path.join(WORK, "long.toml"), BASE.replace('end_time = "3 us"', 'end_time = "40 us"'))
lmesh = os.path.join(L, "long_mesh.h5")
run([TOOL["mesher"], long_scene, "-o", lmesh, "--quiet"])
out = os.path.join(L, "race.h5")
first = subprocess.Popen([TOOL["solver"], lmesh, "-o", out, "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
t0 = time.time()
while not os.path.exists(out + ".work") and first.poll() is None and time.time() - t0 < 30:
    time.sleep(0.01)
running = first.poll() is None
if running:
    first.send_signal(signal.SIGSTOP)  # held mid-run (its lock with it) while the second one tries
rc2, msg2 = run([TOOL["solver"], lmesh, "-o", out, "--force", "--quiet"])
if running:
    first.send_signal(signal.SIGCONT)
o1, e1 = first.communicate(timeout=120)
ok = running and rc2 == 5 and out in msg2 and first.returncode == 0 and os.path.exists(out)
record("lock", "solver --force while another solver writes the same output", ok,
       f"second rc={rc2}, first rc={first.returncode}, first still running when the second started: {running}" +
       ("" if ok else "\n      " + (msg2 + e1)[-500:]))

# ---- 2. Write errors: a file-size limit (ulimit -f) at several sizes.
F = os.path.join(WORK, "fsize")
os.makedirs(F)
sizes = {t: (sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(good[t]) for f in fs)
             if os.path.isdir(good[t]) else os.path.getsize(good[t])) for t in good}
n = 0
for tool in ("mesher", "solver", "fragfind", "subgrid", "stats"):
    limits = sorted({0, 512, 4096, sizes[tool] // 3, sizes[tool] * 9 // 10})
    for lim in limits:
        n += 1
        out = os.path.join(F, f"{n:02d}_" + os.path.basename(good[tool]))
        rc, msg = run(args_for(tool, out), fsize=lim)
        left = leftovers(F, f"{n:02d}_")
        sides = [p for p in side_files(tool, out) if os.path.exists(p) and not p.endswith(".work")]
        ok = rc == 5 and out in msg and not os.path.exists(out) and not left and not sides
        record("write error", f"{tool} under ulimit -f {lim} bytes", ok,
               f"rc={rc}" + (f", left {left + sides}" if left or sides else "") +
               ("" if ok else "\n      " + msg.strip()[-500:]))
    # --force over a complete output: the old one stays as it was.
    out = os.path.join(F, "old_" + os.path.basename(good[tool]))
    run(args_for(tool, out))
    before = snapshot_of([out] + [p for p in side_files(tool, out) if not p.endswith(".work")])
    rc, msg = run(args_for(tool, out) + ["--force"], fsize=sizes[tool] // 3)
    ok = rc == 5 and out in msg and snapshot_of(list(before)) == before and not leftovers(F, "old_")
    record("write error", f"{tool} --force over a complete output under ulimit -f {sizes[tool] // 3}", ok,
           f"rc={rc}" + ("" if ok else "\n      " + msg.strip()[-500:]))

# A summary on a full stdout.
for tool in ("mesher", "solver", "fragfind", "subgrid", "stats"):
    out = os.path.join(F, "full_" + os.path.basename(good[tool]))
    with open("/dev/full", "w") as full:
        rc, msg = run(args_for(tool, out), stdout=full)
    ok = rc == 5 and "standard output" in msg
    record("write error", f"{tool} with its summary to /dev/full", ok,
           f"rc={rc}" + ("" if ok else "\n      " + msg.strip()[-500:]))

# ---- 3. stats --force over a complete folder when plotting fails.
S = os.path.join(WORK, "stats_commit")
os.makedirs(S)
stub = write(os.path.join(WORK, "gnuplot_fails"), "#!/bin/sh\necho 'gnuplot stub: failing on purpose' >&2\nexit 1\n")
os.chmod(stub, 0o755)
half = write(os.path.join(WORK, "gnuplot_half"), "#!/bin/sh\n[ -e half.done ] && exit 1\ntouch half.done\n"
             "exec gnuplot \"$@\"\n")
os.chmod(half, 0o755)
plots_scene = write(os.path.join(WORK, "scene_svg.toml"), BASE + '\n[stats]\nplot_formats = ["svg"]\n')
have_gnuplot = shutil.which("gnuplot") is not None
for name, prog in [("a gnuplot that exits 1", stub), ("a gnuplot that fails on the second plot", half)]:
    if prog == half and not have_gnuplot:
        continue
    out = os.path.join(S, "stats")
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ)
    if have_gnuplot:
        env.pop("GNUPLOT", None)
        rc0, msg0 = run(args_for("stats", out, plots_scene), env=env)
    else:  # the complete folder without plots, the failing run with them
        rc0, msg0 = run(args_for("stats", out, plain_scene), env=env)
    before = snapshot_of([out])
    env["GNUPLOT"] = prog
    rc, msg = run(args_for("stats", out, plots_scene) + ["--force"], env=env)
    ok = rc0 == 0 and rc == 5 and snapshot_of([out]) == before and not leftovers(S, "stats")
    record("folder commit", f"stats --force over a complete folder, {name}", ok,
           f"rc={rc}" + ("" if ok else f" (first run rc={rc0})\n      " + (msg0 + msg).strip()[-500:]))

# ---- The inputs were never modified.
record("inputs", "every input as it was", snapshot_of(list(inputs_before)) == inputs_before, "")

failed = [r for r in results if not r[2]]
for cls, name, ok, d in results:
    print(("ok   " if ok else "FAIL ") + f"[{cls}] {name}: {d}")
counts = {}
for cls, *_ in results:
    counts[cls] = counts.get(cls, 0) + 1
print("\n" + ", ".join(f"{k}: {v}" for k, v in counts.items()) + f"; {len(results)} cases, {len(failed)} failed")
sys.exit(1 if failed else 0)
