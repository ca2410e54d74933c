#!/usr/bin/env python3
"""Prints one line per project translation unit of a build's compile_commands.json:
a hash of the command clang-tidy reads it with, then the source's path relative to ROOT.
The hash leaves out what differs between two clones of the same commit (the clone's own
path, the object's name), so an unchanged file keeps its hash from clone to clone while
any change in its defines, include paths, standard or warning flags changes it.
Usage: scripts/tidy-flags.py BUILD_DIR ROOT"""
import hashlib
import json
import os
import shlex
import sys


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    build, root = sys.argv[1], os.path.realpath(sys.argv[2])
    try:
        with open(os.path.join(build, "compile_commands.json"), encoding="utf-8") as f:
            db = json.load(f)
    except (OSError, ValueError) as e:
        print(f"tidy-flags: {build}/compile_commands.json: {e}", file=sys.stderr)
        return 1
    out = {}
    for e in db:
        src = os.path.realpath(os.path.join(e["directory"], e["file"]))
        rel = os.path.relpath(src, root)
        if rel.startswith("..") or rel.startswith("build/"):
            continue
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        kept, skip = [], False
        for a in args:
            if skip:
                skip = False
                continue
            if a == "-o":
                skip = True
                continue
            if a == "-c" or os.path.realpath(os.path.join(e["directory"], a)) == src:
                continue
            kept.append(a.replace(root, "<root>"))
        out.setdefault(rel, set()).add("\0".join(kept))
    for rel in sorted(out):
        # A source compiled by several targets: every one of its commands counts.
        h = hashlib.sha1("\n".join(sorted(out[rel])).encode()).hexdigest()[:16]
        print(h, rel)
    return 0


if __name__ == "__main__":
    sys.exit(main())
