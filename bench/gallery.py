#!/usr/bin/env python3
"""Renders every examples/*/*.toml at 512 px on the long side into
docs/images/gallery/ and rewrites the table in docs/gallery.md between its
markers.

    cargo build --release && python3 bench/gallery.py [--only NAME ...]

Each render's summary line gives the elements, shots and the preprocess
(mesh, form factors or ray casting, solve) and postprocess (render) seconds.
The paper's figure and the sentence on what differs from the paper come from
bench/gallery.json, keyed by the scene file under examples/ (a scene not
listed there still renders, with its row saying so). Standard library only.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BINARY = ROOT / "target" / "release" / "twopass"
OUT = ROOT / "docs" / "images" / "gallery"
DOC = ROOT / "docs" / "gallery.md"
META = Path(__file__).resolve().parent / "gallery.json"
LONG_SIDE = 512
BEGIN = "<!-- gallery:begin (bench/gallery.py rewrites this table) -->"
END = "<!-- gallery:end -->"


def size_of(scene):
    """The render size: the scene's camera scaled to LONG_SIDE."""
    with open(scene, "rb") as f:
        cam = tomllib.load(f).get("camera", {})
    w, h = cam.get("width", 256), cam.get("height", 256)
    s = LONG_SIDE / max(w, h)
    return round(w * s), round(h * s)


def parse_summary(line):
    """Elements, shots, preprocess and postprocess seconds of a summary."""
    parts = line.split(";")
    num = lambda pat: int(re.search(pat, line).group(1))
    pre = sum(float(x) for x in re.findall(r"([\d.]+) s\b", parts[1]))
    post = float(re.search(r"render ([\d.]+) s", line).group(1))
    return {
        "elements": num(r"(\d+) elements"),
        "shots": num(r"(\d+) shots"),
        "pre": pre,
        "post": post,
    }


def render(scene, key, meta):
    w, h = size_of(scene)
    png = OUT / (key.replace("/", "-").removesuffix(".toml") + ".png")
    cmd = [str(BINARY), "render", str(scene), "-o", str(png),
           "--width", str(w), "--height", str(h)] + meta.get("args", [])
    t0 = time.monotonic()
    run = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if run.returncode != 0:
        sys.exit(f"{scene}: twopass failed:\n{run.stderr}")
    line = [l for l in run.stderr.splitlines() + run.stdout.splitlines()
            if " elements" in l and "render " in l][-1]
    row = parse_summary(line)
    row.update(key=key, png=png, wall=wall, size=(w, h))
    print(f"{key}: {w}x{h}, {row['elements']} elements, {row['shots']} shots, "
          f"pre {row['pre']:.1f} s, post {row['post']:.1f} s, wall {wall:.1f} s",
          flush=True)
    return row


def table(rows, meta, total, load):
    out = [BEGIN, "",
           f"Rendered by `python3 bench/gallery.py` in {total:.0f} s wall "
           f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
           f"{os.cpu_count()} cores, load average {load:.1f} at the start).", "",
           "| image | paper | elements | shots | preprocess s | postprocess s "
           "| what differs from the paper, and why |",
           "|---|---|---:|---:|---:|---:|---|"]
    for r in rows:
        m = meta.get(r["key"], {})
        rel = r["png"].relative_to(DOC.parent).as_posix()
        out.append(
            f"| <img src=\"{rel}\" width=\"256\"><br>`examples/{r['key']}` "
            f"| {m.get('figure', '?')} | {r['elements']} | {r['shots']} "
            f"| {r['pre']:.1f} | {r['post']:.1f} "
            f"| {m.get('differs', 'Not described yet: add it to bench/gallery.json.')} |")
    out += ["", END]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="keys (e.g. vanity/scene.toml) to render")
    args = ap.parse_args()
    if not BINARY.exists():
        sys.exit(f"{BINARY} is missing: run cargo build --release first")
    meta = {k: v for k, v in json.loads(META.read_text()).items()
            if not k.startswith("_")}
    OUT.mkdir(parents=True, exist_ok=True)
    scenes = sorted((ROOT / "examples").glob("*/*.toml"))
    keys = [s.relative_to(ROOT / "examples").as_posix() for s in scenes]
    # The paper's order first (the sidecar's order), then the rest.
    order = {k: i for i, k in enumerate(meta)}
    pairs = sorted(zip(keys, scenes), key=lambda p: (order.get(p[0], len(order)), p[0]))
    if args.only:
        pairs = [p for p in pairs if p[0] in args.only]
    load = os.getloadavg()[0]
    t0 = time.monotonic()
    rows = [render(s, k, meta.get(k, {})) for k, s in pairs]
    total = time.monotonic() - t0
    print(f"total {total:.1f} s", flush=True)
    if args.only:
        return  # a partial run leaves the table alone
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        sys.exit(f"{DOC}: the markers {BEGIN!r} and {END!r} are missing")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    DOC.write_text(head + table(rows, meta, total, load) + tail)


if __name__ == "__main__":
    main()
