#!/usr/bin/env python3
"""Worst-case stack of a firmware image, from GCC's call-graph files (-fcallgraph-info=su).

usage: stack_usage.py [--indirect FILE.c[:REGEX] ...] [--isr NAME ...] [--json] CI_FILE...

Each .ci file holds, per function, its own frame ("N bytes (static)") and its calls. The worst
case is the deepest path from main plus, on top, the deepest path of each interrupt handler
(--isr: they are counted as if all nested, each with the Cortex-M4F's exception frame with
the FPU state, 104 bytes). An indirect call (the HAL's operations, the law table) may reach any
function defined in the --indirect sources whose name matches its REGEX (all of them without one). Functions without a frame in the files (libgcc and
newlib leaves: memcpy, memset, the soft division) are counted at LEAF_BOUND bytes each and
listed. A frame that is not static (alloca, a variable-length array) or a recursion is an
error (exit 1): no bound can be stated.
"""
import argparse
import json
import re
import sys

LEAF_BOUND = 64      # bytes assumed for a library leaf without a .ci frame
EXC_FRAME_FP = 104   # Cortex-M4F exception entry with the FPU context stacked

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r'(\d+) bytes \((static|dynamic|dynamic,bounded)\)')


def load(files):
    frame, kind, source, calls = {}, {}, {}, {}
    for path in files:
        with open(path) as f:
            text = f.read()
        for name, label in NODE.findall(text):
            m = FRAME.search(label)
            if m:
                frame[name] = int(m.group(1))
                kind[name] = m.group(2)
                parts = label.split("\\n")
                source[name] = parts[1].split(":")[0] if len(parts) > 1 else ""
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)
    return frame, kind, source, calls


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ci", nargs="+")
    ap.add_argument("--indirect", action="append", default=[],
                    help="FILE.c[:REGEX]: the functions of FILE.c (matching REGEX) that indirect calls may reach")
    ap.add_argument("--isr", action="append", default=[], help="an interrupt handler (counted on top of main)")
    ap.add_argument("--root", default="main")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    frame, kind, source, calls = load(a.ci)
    bad = [f"{n}: {k} frame" for n, k in kind.items() if k != "static"]
    rules = [(x.split(":", 1) + [""])[:2] for x in a.indirect]
    targets = sorted(n for n, s in source.items()
                     if any(s.endswith(f) and re.match(r, n.split(":")[-1]) for f, r in rules))
    leaves = set()
    memo, onpath = {}, []

    def depth(n):
        """(bytes, path) of the deepest call chain from n."""
        if n in memo:
            return memo[n]
        if n in onpath:
            bad.append("recursion: " + " -> ".join(onpath[onpath.index(n):] + [n]))
            return 0, [n]
        if n == "__indirect_call":
            succ, own = targets, 0
        elif n in frame:
            succ, own = sorted(calls.get(n, ())), frame[n]
        else:
            leaves.add(n)
            memo[n] = (LEAF_BOUND, [n])
            return memo[n]
        onpath.append(n)
        best = (0, [])
        for s in succ:
            d = depth(s)
            if d[0] > best[0]:
                best = d
        onpath.pop()
        memo[n] = (own + best[0], [n] + best[1])
        return memo[n]

    if a.root not in frame:
        print(f"stack_usage: no frame for the root '{a.root}' in the call-graph files", file=sys.stderr)
        return 1
    main_b, main_p = depth(a.root)
    isrs = []
    for h in a.isr:
        if h in frame:
            b, p = depth(h)
            isrs.append((h, b + EXC_FRAME_FP, p))
    total = main_b + sum(b for _, b, _ in isrs)
    res = {"worst_case_bytes": total, "main_bytes": main_b, "main_path": main_p,
           "isr": {h: {"bytes": b, "path": p} for h, b, p in isrs},
           "library_leaves": sorted(leaves), "leaf_bound_bytes": LEAF_BOUND, "errors": bad}
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"worst-case stack: {total} B = main {main_b} B" +
              "".join(f" + {h} {b} B" for h, b, _ in isrs) + " (handlers as if nested, 104 B frames)")
        print("  deepest from main: " + " -> ".join(main_p))
        if leaves:
            print(f"  library leaves counted at {LEAF_BOUND} B each: " + ", ".join(sorted(leaves)))
    for b in bad:
        print("stack_usage: " + b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
