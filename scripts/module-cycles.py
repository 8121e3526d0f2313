#!/usr/bin/env python3
"""Module import cycles inside the workspace's crates (README "Layout").

Reads every crate's `src`, takes the modules each module names through `super::` and
`crate::` paths (comments and `#[cfg(test)]` parts left out), and prints every strongly connected
set of more than one module. Exits 1 when a cycle is found that is not listed in ALLOWED.
"""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates")
# Cycles kept on purpose, with the reason.
ALLOWED = {
    # The egui panels are drawing functions of `AppUi`; `AppUi::ui` calls them.
    frozenset({"app::panels", "app::ui"}),
}


def modules():
    edges = {}
    for crate in sorted(os.listdir(ROOT)):
        src = os.path.join(ROOT, crate, "src")
        for dirpath, _, files in os.walk(src):
            for f in files:
                if not f.endswith(".rs"):
                    continue
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, src)[:-3].split(os.sep)
                parts = rel[:-1] if rel[-1] in ("mod", "lib") else rel
                me = "::".join([crate] + parts)
                text = open(path, encoding="utf-8").read().split("#[cfg(test)]")[0]
                text = "\n".join(l for l in text.split("\n") if not l.strip().startswith("//"))
                # `super::` names the parent of the module, for `x.rs` and `x/mod.rs` alike.
                base = parts[:-1]
                deps = set()
                for m in re.finditer(r"\b(super|crate)::([a-z_]+(?:::[a-z_]+)*)", text):
                    kind, p = m.groups()
                    full = (base if kind == "super" else []) + p.split("::")
                    for k in range(len(full), 0, -1):
                        cand = os.path.join(src, *full[:k])
                        if os.path.isfile(cand + ".rs") or os.path.isfile(os.path.join(cand, "mod.rs")):
                            t = "::".join([crate] + full[:k])
                            if t != me and not me.startswith(t + "::"):
                                deps.add(t)
                            break
                edges[me] = deps
    return edges


def cycles(edges):
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in list(edges):
        if v not in index:
            visit(v)
    return out


def main():
    edges = modules()
    bad = 0
    for comp in cycles(edges):
        allowed = frozenset(comp) in ALLOWED
        bad += not allowed
        print(("allowed" if allowed else "error") + ": module cycle " + " <-> ".join(sorted(comp)),
              file=sys.stdout if allowed else sys.stderr)
        for a in sorted(comp):
            for b in sorted(edges[a] & comp):
                print(f"    {a} uses {b}", file=sys.stdout if allowed else sys.stderr)
    print(f"module cycles: {len(edges)} modules, {bad} cycle(s) not allowed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
