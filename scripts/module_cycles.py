#!/usr/bin/env python3
"""Finds import circles between the modules of src/ (issue 18).

Every src/**/*.rs file is a module (`src/a/b.rs` and `src/a/b/mod.rs` are
`a::b`; `lib.rs` is the library's root, `main.rs` the binary's, and the
files its `mod` declarations reach belong to the binary); an inline
`mod name { ... }` (the `tests` modules) is a module of its own, so a test
using what its module's users use is no circle. A module names another
through `use crate::...`, `crate::...` paths in code, `super::...`,
`self::...` and paths starting with one of its child modules; a path names
the longest existing module prefix. Declarations are not uses: `mod x;`,
and `pub use` lines re-exporting the module's own descendants. Nor is a
module's use of its own ancestors: a child sees its parent's private
items and shares its concept (`postprocess::edges` using the
`Postprocess` its parent defines is nesting, not a circle); what counts
is a loop that passes through modules neither of which contains the
other (siblings, cousins).

Prints every strongly connected component (Tarjan) of more than one module,
with the lines that make its edges, and exits 1 if there is any.

    python3 scripts/module_cycles.py [SRC_DIR]
"""

import pathlib
import re
import sys

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def strip(text):
    """Blanks comments, strings and char literals, keeping offsets and lines."""
    out = []
    i, n = 0, len(text)

    def blank(s):
        return "".join(c if c == "\n" else " " for c in s)

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(blank(text[i:j]))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(blank(text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not re.match(r"\w", text[i - 1])):
            hashes = re.match(r"r(#*)\"", text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            j = n if end < 0 else end + 1 + len(hashes)
            out.append(blank(text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(blank(text[i : j + 1]))
            i = j + 1
        elif c == "'":
            m = re.match(r"'(\\(x[0-9a-fA-F]{2}|u\{[0-9a-fA-F]+\}|.)|[^\\'])'", text[i:])
            if m:
                out.append(blank(m.group(0)))
                i += len(m.group(0))
            else:  # a lifetime
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching(text, open_at):
    """The offset of the brace closing the one at `open_at`."""
    depth = 0
    for j in range(open_at, len(text)):
        if text[j] == "{":
            depth += 1
        elif text[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(text)


def use_paths(tree):
    """Expands a use tree (`a::{b, c::d as e, self}`) into segment lists."""
    tokens = re.findall(IDENT + r"|::|[{},*]", tree)
    pos = 0

    def parse(prefix):
        nonlocal pos
        paths = []
        path = list(prefix)
        while pos < len(tokens):
            t = tokens[pos]
            if t == "{":
                pos += 1
                while pos < len(tokens) and tokens[pos] != "}":
                    paths += parse(path)
                    if pos < len(tokens) and tokens[pos] == ",":
                        pos += 1
                pos += 1
                return paths
            if t in (",", "}"):
                break
            pos += 1
            if t == "::":
                continue
            if t == "as":
                pos += 1  # the alias
                continue
            if t == "self" and path:
                continue  # `a::{self}` is `a`
            if t == "*":
                continue
            path.append(t)
        return paths + [path]

    return parse([])


class Crate:
    def __init__(self, name, src, root_file):
        self.name = name
        self.src = src
        self.modules = {}  # path tuple -> (file, stripped text, span)
        self.files = {}  # file -> path tuple
        self.visit(root_file, ())

    def visit(self, file, path):
        text = strip(file.read_text())
        self.files[file] = path
        self.modules[path] = (file, 0, len(text))
        self.texts = getattr(self, "texts", {})
        self.texts[file] = text
        for m in re.finditer(r"\bmod\s+(" + IDENT + r")\s*([;{])", text):
            child = m.group(1)
            inner = self.inline_path(file, text, m.start(), path)
            if m.group(2) == "{":
                end = matching(text, m.end() - 1)
                self.modules[inner + (child,)] = (file, m.end() - 1, end)
                continue
            base = file.parent if file.name in ("lib.rs", "main.rs", "mod.rs") else file.with_suffix("")
            for cand in (base / (child + ".rs"), base / child / "mod.rs"):
                if cand.exists():
                    self.visit(cand, inner + (child,))
                    break

    def inline_path(self, file, text, at, file_path):
        """The module (file's, or an inline one inside it) holding offset `at`."""
        best, best_len = file_path, -1
        for path, (f, start, end) in self.modules.items():
            if f == file and start < at < end and start > 0 and start > best_len:
                best, best_len = path, start
        return best

    def resolve(self, segs, here):
        """The longest existing module a path from module `here` names."""
        if not segs:
            return None
        if segs[0] == "crate":
            base, rest = (), segs[1:]
        elif segs[0] == "super":
            base, rest = here, segs
            while rest and rest[0] == "super":
                base, rest = base[:-1], rest[1:]
        elif segs[0] == "self":
            base, rest = here, segs[1:]
        elif here + (segs[0],) in self.modules:
            base, rest = here, segs
        else:
            return None
        for s in rest:
            if base + (s,) in self.modules:
                base = base + (s,)
            else:
                break
        return base

    def edges(self):
        """module -> {module: [file:line, ...]}"""
        out = {m: {} for m in self.modules}
        for file, text in self.texts.items():
            file_path = self.files[file]
            line_of = lambda at: text.count("\n", 0, at) + 1
            used = []  # (offset, segments, is_reexport)
            spans = []
            for m in re.finditer(r"(\bpub(\s*\([^)]*\))?\s+)?\buse\s+([^;]+);", text):
                spans.append((m.start(), m.end()))
                for segs in use_paths(m.group(3)):
                    used.append((m.start(), segs, bool(m.group(1))))
            code = list(text)
            for s, e in spans:
                code[s:e] = " " * (e - s)
            code = "".join(code)
            path_re = r"(?<![\w:$])(?:\$)?(" + IDENT + r"(?:\s*::\s*" + IDENT + r")+)"
            for m in re.finditer(path_re, code):
                segs = re.split(r"\s*::\s*", m.group(1))
                used.append((m.start(), segs, False))
            for at, segs, reexport in used:
                here = self.inline_path(file, text, at, file_path)
                target = self.resolve(segs, here)
                if target is None or target == here:
                    continue
                if reexport and target[: len(here)] == here:
                    continue  # `pub use child::X`: a declaration
                if len(target) < len(here) and here[: len(target)] == target:
                    continue  # a child using its ancestor's items: nesting
                out[here].setdefault(target, []).append(f"{file.relative_to(self.src.parent)}:{line_of(at)}")
        return out

    def label(self, path):
        return "::".join((self.name,) + path) if path else self.name


def tarjan(graph):
    index, low, stack, on, comps = {}, {}, [], set(), []
    counter = [0]

    def connect(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            comps.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            connect(v)
    return comps


def main():
    src = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent / "src")
    crates = [Crate(n, src, src / f) for n, f in (("crate", "lib.rs"), ("main", "main.rs")) if (src / f).exists()]
    found = 0
    modules = 0
    for crate in crates:
        edges = crate.edges()
        modules += len(edges)
        graph = {m: sorted(t) for m, t in edges.items()}
        for comp in tarjan(graph):
            if len(comp) < 2:
                continue
            found += 1
            members = set(comp)
            names = sorted(crate.label(m) for m in comp)
            print(f"circle: {' <-> '.join(names)}")
            for m in sorted(comp):
                for t in sorted(edges[m]):
                    if t in members:
                        where = edges[m][t]
                        more = f" (+{len(where) - 1} more)" if len(where) > 1 else ""
                        print(f"    {crate.label(m)} -> {crate.label(t)}: {where[0]}{more}")
    if found:
        print(f"{found} import circle(s) among {modules} modules")
        return 1
    print(f"no import circles among {modules} modules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
