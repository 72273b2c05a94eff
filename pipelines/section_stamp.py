#!/usr/bin/python3
"""Prints the named sections of a scene as canonical JSON: the stamp a pipeline
stage depends on, so that a stage reruns only when its own sections change.
Usage: section_stamp.py SCENE.toml SECTION [SECTION ...]
(uses Python's tomllib, Python >= 3.11, as on Debian 12)."""
import json
import sys
import tomllib

path, sections = sys.argv[1], sys.argv[2:]
try:
    with open(path, "rb") as f:
        scene = tomllib.load(f)
except (OSError, tomllib.TOMLDecodeError) as e:
    sys.exit(f"section_stamp: scene '{path}': {e}")
print(json.dumps({s: scene.get(s) for s in sections}, sort_keys=True, indent=1))
