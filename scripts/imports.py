#!/usr/bin/env python3
"""The library's module graph: which top-level module of src/ names which (`crate::x`), and the
cycles among them (strongly connected components). docs/ARCHITECTURE.md, "The floors".

    python3 scripts/imports.py            # the cycles, then every module's imports
    python3 scripts/imports.py planning   # the modules inside src/planning/ instead

The binary's `cli/` is left out (it sits above everything). Comments are ignored; a name in a
string literal is not.
"""
import os
import re
import sys
from collections import defaultdict

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")


def module_of(rel, inside):
    parts = rel.split(os.sep)
    if inside:
        parts = parts[1:]
    return parts[0][:-3] if len(parts) == 1 else parts[0]


def graph(inside=None):
    root = os.path.join(SRC, inside) if inside else SRC
    edges = defaultdict(set)
    pattern = re.compile(r"crate::%s([a-z_]+)" % (re.escape(inside) + "::" if inside else ""))
    for dirpath, _, files in os.walk(root):
        for f in files:
            if not f.endswith(".rs"):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, SRC)
            if rel in ("lib.rs", "main.rs") or rel.startswith("cli" + os.sep):
                continue
            if inside and rel == os.path.join(inside, "mod.rs"):
                continue
            m = module_of(rel, inside)
            text = re.sub(r"//[^\n]*", "", open(path, encoding="utf-8").read())
            targets = set(pattern.findall(text))
            if inside:
                targets |= set(re.findall(r"\bsuper::([a-z_]+)", text))
            for t in targets:
                if t != m:
                    edges[m].add(t)
    return edges


def cycles(edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    nodes = sorted(set(edges) | {t for ts in edges.values() for t in ts})

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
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
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            visit(v)
    return nodes, out


def main():
    inside = sys.argv[1] if len(sys.argv) > 1 else None
    edges = graph(inside)
    nodes, comps = cycles(edges)
    print(f"{len(comps)} cycle(s)")
    for c in comps:
        print("  cycle:", " ".join(c))
    for n in nodes:
        print(f"{n} -> {' '.join(sorted(edges.get(n, ()))) or '-'}")


if __name__ == "__main__":
    main()
