#!/usr/bin/env python3
"""make check-docs (part of make test): every shell command in the docs is run, dry-run or
marked as shown only, and the ones that run, run as written.

A fenced block's info string says what it is (docs/README.md, "Commands in these docs"):

    ```sh run          run here from the repository root, as one `sh -e` script; must exit 0
    ```sh run netns    the same inside a private network namespace (unshare -n, multicast on lo),
                       for LCM's udpm URL; skipped, and said so, where unshare is not allowed
    ```sh dry-run      every line is a `make ...` command: `make -n ...` must succeed and print
    ```sh shown        shown only (a board, a display, the network, a second terminal):
                       checked as shell syntax (`sh -n`), never run
    ```text / ```yaml / ```c ...   not a command

A block of sh, bash, shell or console without one of the three classes fails, and so does a
block without an info string, so a command cannot slip in unmarked. Every relative link
(`[text](path#anchor)`) must name a file that exists and, in a checked Markdown file, a heading
that exists. A `timeout=S` word gives a
run block more than the default 120 s.

Usage: docs_check.py [--list] [FILE.md ...]   (default: README.md docs/*.md tools/README.md
robots/README.md)
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import time

SHELLS = {"sh", "bash", "shell", "console"}
CLASSES = {"run", "dry-run", "shown"}
DEFAULT_FILES = ["README.md", *sorted(glob.glob("docs/*.md")), "tools/README.md", "robots/README.md"]
NETNS_SETUP = "ip link set lo up && ip route add 224.0.0.0/4 dev lo"
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")


def blocks(path):
    """(line, info words, text) of each fenced block of a Markdown file."""
    out, cur = [], None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            m = FENCE.match(line.rstrip("\n"))
            if cur is None:
                if m:
                    cur = (n, m.group(2), m.group(3).strip().split(), [])
            elif m and m.group(2).startswith(cur[1][0]) and len(m.group(2)) >= len(cur[1]) and not m.group(3).strip():
                out.append((cur[0], cur[2], "".join(cur[3])))
                cur = None
            else:
                cur[3].append(line)
    if cur is not None:
        out.append((cur[0], cur[2], None))  # never closed
    return out


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as dashes."""
    h = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return h.replace(" ", "-")


def headings(path):
    text = re.sub(r"^```.*?^```", "", open(path, encoding="utf-8").read(), flags=re.S | re.M)
    return {slug(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", text, re.M)}


def bad_links(path):
    """Relative links of a Markdown file whose file or heading does not exist."""
    out = []
    text = open(path, encoding="utf-8").read()
    for m in re.finditer(r"\]\(([^)\s]+)\)", text):
        link = m.group(1)
        if re.match(r"^[a-z]+:", link):
            continue  # http:, https:, mailto:
        target, _, anchor = link.partition("#")
        full = os.path.normpath(os.path.join(os.path.dirname(path), target)) if target else os.path.normpath(path)
        line = text.count("\n", 0, m.start()) + 1
        if not os.path.exists(full):
            out.append(f"{path}:{line}: link to {link}: no such file")
        elif anchor and full.endswith(".md") and anchor not in headings(full):
            out.append(f"{path}:{line}: link to {link}: no such heading in {full}")
    return out


def clean_env():
    env = dict(os.environ)
    for k in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "MAKEOVERRIDES"):
        env.pop(k, None)  # the commands run as a user types them, not as part of make test's make
    # .venv/bin's programs import this tree's rrr_tools: .venv's editable install names the
    # checkout that last installed it, which need not be this one (a second worktree, say)
    tools = os.path.abspath("tools")
    env["PYTHONPATH"] = tools + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def can_unshare():
    if not shutil.which("unshare") or not shutil.which("ip"):
        return False
    r = subprocess.run(["unshare", "-n", "sh", "-c", NETNS_SETUP], capture_output=True)
    return r.returncode == 0


def commands(text):
    """The block's command lines (comments and blank lines dropped, continuations joined)."""
    lines, acc = [], ""
    for raw in text.splitlines():
        s = raw.rstrip()
        if s.endswith("\\"):
            acc += s[:-1] + " "
            continue
        s = acc + s
        acc = ""
        if s.strip() and not s.strip().startswith("#"):
            lines.append(s.strip())
    return lines


def main(argv):
    listing = "--list" in argv
    files = [a for a in argv if a != "--list"] or DEFAULT_FILES
    env = clean_env()
    netns = None
    fails, counts, t_all = [], {"run": 0, "dry-run": 0, "shown": 0, "skipped": 0}, time.monotonic()
    for path in files:
        if not os.path.exists(path):
            fails.append(f"{path}: no such file")
            continue
        fails.extend(bad_links(path))
        for line, info, text in blocks(path):
            where = f"{path}:{line}"
            if text is None:
                fails.append(f"{where}: a fenced block that is never closed")
                continue
            if not info:
                fails.append(f"{where}: a block without an info string (mark it: sh run, sh dry-run, "
                             f"sh shown, or text, yaml ...)")
                continue
            lang, words = info[0].lower(), info[1:]
            if lang not in SHELLS:
                continue
            cls = [w for w in words if w in CLASSES]
            if len(cls) != 1:
                fails.append(f"{where}: a {lang} block must be marked with one of run, dry-run, shown "
                             f"(info string: '{' '.join(info)}')")
                continue
            cls = cls[0]
            cmds = commands(text)
            if listing:
                for c in cmds:
                    print(f"{where}\t{cls}\t{c}")
                counts[cls] += 1
                continue
            t0 = time.monotonic()
            if cls == "shown":
                r = subprocess.run(["sh", "-n"], input=text, text=True, capture_output=True)
                if r.returncode != 0:
                    fails.append(f"{where}: shown block is not valid shell: {r.stderr.strip()}")
                counts["shown"] += 1
                continue
            if cls == "dry-run":
                ok = True
                for c in cmds:
                    if not c.startswith("make "):
                        fails.append(f"{where}: a dry-run block holds make commands only, not '{c}'")
                        ok = False
                        continue
                    r = subprocess.run(["sh", "-c", "make -n --no-print-directory " + c[len("make "):]],
                                       env=env, text=True, capture_output=True, timeout=120)
                    if r.returncode != 0 or not r.stdout.strip():
                        fails.append(f"{where}: make -n of '{c}' failed or printed nothing: "
                                     f"{(r.stdout + r.stderr).strip()[-400:]}")
                        ok = False
                counts["dry-run"] += 1
                print(f"docs-check: {where} dry-run {'ok' if ok else 'FAILED'} "
                      f"({len(cmds)} commands, {time.monotonic() - t0:.1f} s)", flush=True)
                continue
            # run
            limit = 120
            for w in words:
                if w.startswith("timeout="):
                    limit = float(w.split("=", 1)[1])
            script = "set -e\n" + text
            argvs = ["sh", "-c", script]
            if "netns" in words:
                if netns is None:
                    netns = can_unshare()
                if not netns:
                    counts["skipped"] += 1
                    print(f"docs-check: {where} run netns SKIPPED (unshare -n is not allowed here: root "
                          f"or CAP_SYS_ADMIN needed)", flush=True)
                    continue
                argvs = ["unshare", "-n", "sh", "-c", f"set -e\n{NETNS_SETUP}\n{text}"]
            try:
                r = subprocess.run(argvs, env=env, text=True, capture_output=True, timeout=limit)
                ok = r.returncode == 0
                why = f"exit {r.returncode}: {(r.stdout + r.stderr).strip()[-800:]}"
            except subprocess.TimeoutExpired:
                ok, why = False, f"still running after {limit:g} s"
            counts["run"] += 1
            dt = time.monotonic() - t0
            print(f"docs-check: {where} run {'ok' if ok else 'FAILED'} ({len(cmds)} commands, {dt:.1f} s)",
                  flush=True)
            if not ok:
                fails.append(f"{where}: {why}")
    if listing:
        return 0
    for f in fails:
        print(f"docs-check: {f}")
    print(f"docs-check: {len(files)} files; blocks run {counts['run']}, dry-run {counts['dry-run']}, "
          f"shown {counts['shown']}, skipped {counts['skipped']}; {len(fails)} failed "
          f"({time.monotonic() - t_all:.0f} s)")
    return 1 if fails else 0


if __name__ == "__main__":
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    sys.exit(main(sys.argv[1:]))
