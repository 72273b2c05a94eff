#!/usr/bin/python3
"""Runs a command and records how it ended and what it cost, for the studies
(pareto, stability): timed.py LOG [--keep-going] -- COMMAND ARGS...
LOG gets one `key = value` line each: exit_code, wall_s (elapsed), cpu_s (user
+ system time of the command and its children), peak_rss_kb (the largest
resident set of the command or any of its children, getrusage's ru_maxrss),
command. It is written under
a temporary name and renamed, also when the command fails, so a sweep knows
why a run has no output. The exit code is the command's, or 0 with
--keep-going (a failed run of a sweep is a result, not a reason to stop)."""
import os
import shlex
import subprocess
import sys
import time

args = sys.argv[1:]
if "--" not in args or args.index("--") < 1 or args.index("--") == len(args) - 1:
    sys.exit("usage: timed.py LOG [--keep-going] -- COMMAND ARGS...")
split = args.index("--")
log, opts, cmd = args[0], args[1:split], args[split + 1:]
if any(o != "--keep-going" for o in opts):
    sys.exit(f"timed.py: unknown option in {opts}")
t0 = time.monotonic()
proc = subprocess.Popen(cmd)
_, status, usage = os.wait4(proc.pid, 0)
wall = time.monotonic() - t0
code = os.waitstatus_to_exitcode(status)
with open(log + ".tmp", "w") as f:
    f.write(f"exit_code = {code}\nwall_s = {wall:.3f}\ncpu_s = {usage.ru_utime + usage.ru_stime:.3f}\n"
            f"peak_rss_kb = {usage.ru_maxrss}\ncommand = {shlex.join(cmd)}\n")
os.replace(log + ".tmp", log)
sys.exit(0 if opts else (code if code >= 0 else 1))
