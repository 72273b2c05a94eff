#!/usr/bin/python3
"""Writes a variant of a scene with some keys changed, for sweeps (ensembles,
sensitivity, stability): scene_with.py SCENE section.key=VALUE ... > variant.toml
VALUE is written as TOML (quote strings: 'subgrid.fracture_toughness="50 MPa m^1/2"').
A key missing from its section is added; a missing section is appended. The
variant keeps everything else of the scene verbatim (comments included)."""
import re
import sys
import tomllib

path, edits = sys.argv[1], sys.argv[2:]
with open(path) as f:
    lines = f.read().splitlines()
for e in edits:
    key, _, value = e.partition("=")
    section, _, name = key.partition(".")
    if not section or not name or not value:
        sys.exit(f"scene_with: '{e}' is not section.key=value")
    tomllib.loads(f"v = {value}")  # the value must be valid TOML
    start = next((i for i, l in enumerate(lines) if l.strip() == f"[{section}]"), None)
    if start is None:
        lines += ["", f"[{section}]", f"{name} = {value}"]
        continue
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    pat = re.compile(rf"^\s*{re.escape(name)}\s*=")
    hit = next((i for i in range(start + 1, end) if pat.match(lines[i])), None)
    if hit is None:
        lines.insert(start + 1, f"{name} = {value}")
    else:
        lines[hit] = f"{name} = {value}"
text = "\n".join(lines) + "\n"
tomllib.loads(text)
sys.stdout.write(text)
