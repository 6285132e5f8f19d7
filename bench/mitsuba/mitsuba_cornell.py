#!/usr/bin/env python3
"""Mitsuba 3 path-tracing baseline on the shared Cornell box.

Same as `mitsuba_baseline.py cornell` (defaults: the shared Cornell box,
reference noise 0.00053, spp 16 64 256 1024, images cornell_<spp>spp.exr),
kept so that the commands in README.md still work. The optional positional
argument is another scene.xml to render with these defaults.

Usage: /work/venv/bin/python mitsuba_cornell.py [SCENE.xml] [--out DIR] [--json]
"""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the repo
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mitsuba_baseline  # noqa: E402

if __name__ == "__main__":
    sys.exit(mitsuba_baseline.main(preset="cornell"))
