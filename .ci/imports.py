#!/usr/bin/env python3
"""Import circles between the modules of each crate: `python3 .ci/imports.py` lists every
circle and exits 1 if there is one (CI runs it with the lints).

A module is a source file (`foo.rs` or `foo/mod.rs`). Module A depends on module B when A has
`use crate::b::...` or `use super::...` (or a path written out in its code, `crate::b::x`)
naming B or an item in B; a path through a re-export (`crate::params::Params`, which
params/mod.rs re-exports from params/table.rs) counts as naming the module that re-exports
it. Declaring a child (`mod b;`) is no dependency. Standard library only.
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CRATES = ["src", "fmi/src", "study/src", "cli/src", "python/src", "fuzz/src", "fmu-pack/src", "capi/src",
          "fmu-binary/src"]


def modules(src):
    """{module path (a tuple of names): file} for the crate whose root is `src`."""
    out = {}
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "mod":
            parts.pop()
        if parts in (["lib"], ["main"]):
            parts = []
        out[tuple(parts)] = f
    return out


def target(mods, here, path):
    """The module a path (`crate::a::b::C`, `super::x::Y`, `self::z`) names, or None."""
    names = path.split("::")
    if names[0] == "crate":
        base, rest = [], names[1:]
    elif names[0] in ("super", "self"):
        base = list(here)
        while names and names[0] in ("super", "self"):
            if names.pop(0) == "super":
                base = base[:-1]
        rest = names
    else:
        return None
    best = None
    for k in range(len(rest) + 1):
        cand = tuple(base + rest[:k])
        if cand in mods:
            best = cand
    return best


def edges(mods):
    out = {m: set() for m in mods}
    for m, f in mods.items():
        text = f.read_text()
        text = re.sub(r"//[^\n]*", "", text)
        # `use a::{b, c::d}` groups: expand one level.
        for use in re.findall(r"\buse\s+([^;]+);", text):
            use = use.strip()
            mg = re.match(r"^((?:crate|super|self)(?:::\w+)*)::\{(.*)\}$", use, re.S)
            paths = [use]
            if mg:
                paths = [mg.group(1) + "::" + p.strip().split("::{")[0] for p in mg.group(2).split(",") if p.strip()]
            for p in paths:
                p = re.sub(r"\s+as\s+\w+$", "", p).rstrip(":*").rstrip(":")
                t = target(mods, m, p)
                if t is not None and t != m:
                    out[m].add(t)
        for p in re.findall(r"\b((?:crate|super)(?:::\w+)+)", text):
            t = target(mods, m, p)
            if t is not None and t != m:
                out[m].add(t)
    return out


def cycles(graph):
    """Every strongly connected component of more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
                found.append(comp)

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return found


def main():
    bad = 0
    for crate in CRATES:
        src = ROOT / crate
        mods = modules(src)
        graph = edges(mods)
        # A parent that only re-exports its children is no circle with them: drop the edges
        # from a module to its own descendants (the `pub use child::X` of a mod.rs).
        for m in graph:
            graph[m] = {t for t in graph[m] if t[: len(m)] != m or len(t) <= len(m)}
        for comp in cycles(graph):
            bad += 1
            names = ", ".join("::".join(c) or "(root)" for c in sorted(comp))
            print(f"{crate}: import circle among {names}")
        print(f"{crate}: {len(mods)} modules, {sum(len(e) for e in graph.values())} imports")
    if bad:
        sys.exit(f"{bad} import circle(s)")
    print("no import circles")


if __name__ == "__main__":
    main()
