#!/usr/bin/env python3
"""Checks the project's Markdown: every relative link resolves to a file or folder of the checkout, and every
command line in a fenced block that runs a shipped experiment (`brickyard run experiments/NAME.json ...`) still runs,
with few frames and its output sent to a temporary folder.

usage: /usr/bin/python3 tests/docs_check.py SOURCE_DIR BRICKYARD [--links-only]"""
import os
import re
import shlex
import subprocess
import sys
import tempfile

SKIP_DIRS = {".git", "build", "node_modules", "__pycache__"}
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
RUN = re.compile(r"(?:^|\s|/)brickyard\s+run\s+(experiments/[\w.-]+\.json)\b")
FRAMES = "3"


def markdown_files(src):
    for root, dirs, files in os.walk(src):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.startswith(("build", ".gpu", ".wt"))]
        for f in files:
            if f.endswith(".md"):
                yield os.path.join(root, f)


def code_lines(text):
    """The lines of fenced code blocks, with shell line continuations joined."""
    inside = False
    pending = ""
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            inside = not inside
            pending = ""
            continue
        if not inside:
            continue
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        yield pending + line
        pending = ""


def check_links(path, text, src):
    bad = []
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL or an anchor in the same page
        target = target.split("#", 1)[0]
        resolved = os.path.normpath(os.path.join(os.path.dirname(path), target))
        if not os.path.exists(resolved) or not resolved.startswith(os.path.abspath(src)):
            bad.append(f"{os.path.relpath(path, src)}: link '{m.group(1)}' does not resolve")
    return bad


def experiment_command(line, brickyard, out):
    """The argument list that runs the documented command with few frames into `out`, or None."""
    line = line.split(" #", 1)[0].strip()
    m = RUN.search(line)
    if not m:
        return None
    start = line.rfind("brickyard", 0, m.end())
    words = shlex.split(line[start:])
    for stop in ("&&", "|", ";", ">", "2>"):
        if stop in words:
            words = words[: words.index(stop)]
    args = [brickyard]
    skip = False
    for i, w in enumerate(words[1:], 1):
        if skip:
            skip = False
            continue
        if w in ("--out", "--resume", "--frames", "--seeds"):
            skip = True
            continue
        if w.startswith(("--out=", "--resume=", "--frames=", "--seeds=")) or w == "--plot":
            continue
        args.append(w)
    return args + ["--frames", FRAMES, "--out", out, "--force"]


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    src, brickyard = os.path.abspath(sys.argv[1]), sys.argv[2]
    links_only = "--links-only" in sys.argv
    problems, ran = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        for path in sorted(markdown_files(src)):
            text = open(path, encoding="utf-8").read()
            problems += check_links(path, text, src)
            if links_only:
                continue
            for line in code_lines(text):
                out = os.path.join(tmp, f"run{ran}")
                args = experiment_command(line, brickyard, out)
                if args is None:
                    continue
                ran += 1
                r = subprocess.run(args, cwd=src, capture_output=True, text=True, timeout=300)
                if r.returncode != 0:
                    last = (r.stderr.strip().splitlines() or ["(no output)"])[-1]
                    problems.append(f"{os.path.relpath(path, src)}: `{line.strip()}` exited {r.returncode}: {last}")
    for p in problems:
        print(p)
    print(f"{ran} documented experiment commands run, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
