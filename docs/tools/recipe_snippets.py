#!/usr/bin/env python3
# Owns: the code quoted by docs/HACKING.md's recipes, copied from the real files: each block after a marker
# `<!-- snippet: FILE | TEXT -->` is the declaration, definition head or table row of FILE that starts on the
# first line containing TEXT. `--write` recopies every block, `--check` fails naming each stale one.
# Not here: the recipes' prose, the code map (code_map.py).
"""Copy or check the code snippets of docs/HACKING.md's recipes.

    python3 docs/tools/recipe_snippets.py --write
    python3 docs/tools/recipe_snippets.py --check
"""
import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOC = "docs/HACKING.md"
MARKER = re.compile(r"^(?P<indent> *)<!-- snippet: (?P<file>\S+) \| (?P<text>.+) -->$")
ENDERS = ("{", ";", ",", "}")  # a snippet ends on the first line after which brackets balance and that ends so
MAX_LINES = 12                 # [lines] a snippet longer than this is a marker's mistake


class SnippetError(Exception):
    pass


def extract(path, text):
    """The lines of `path` from the first containing `text` to the end of that declaration or row."""
    try:
        with open(os.path.join(ROOT, path), encoding="utf-8") as f:
            lines = f.read().split("\n")
    except OSError as e:
        raise SnippetError(f"{path}: cannot read ({e.strerror})")
    start = next((i for i, line in enumerate(lines) if text in line), None)
    if start is None:
        raise SnippetError(f"{path}: no line contains {text!r}")
    depth = 0
    for i in range(start, min(len(lines), start + MAX_LINES)):
        code = re.sub(r'"(?:\\.|[^"\\])*"', '""', lines[i])  # brackets inside strings do not count
        code = code.split("//")[0].rstrip()
        depth += sum(code.count(c) for c in "({[") - sum(code.count(c) for c in ")}]")
        if depth <= 0 and code.endswith(ENDERS):
            return dedent(lines[start : i + 1])
    raise SnippetError(f"{path}: the snippet starting {text!r} does not end within {MAX_LINES} lines")


def dedent(lines):
    indent = min(len(l) - len(l.lstrip()) for l in lines if l.strip())
    return [l[indent:] for l in lines]


def blocks(lines):
    """(marker index, code block first line, code block end line, file, text, indent) for each snippet marker;
    the block is indented as its marker (inside a list item: the item's indent)."""
    for i, line in enumerate(lines):
        m = MARKER.match(line)
        if not m:
            continue
        fence = m.group("indent") + "```"
        if i + 1 >= len(lines) or not lines[i + 1].startswith(fence):
            raise SnippetError(f"{DOC}:{i + 1}: a snippet marker must be followed by a ``` block as indented")
        end = next((j for j in range(i + 2, len(lines)) if lines[j].startswith(fence)), None)
        if end is None:
            raise SnippetError(f"{DOC}:{i + 2}: unclosed ``` block")
        yield i, i + 2, end, m.group("file"), m.group("text"), m.group("indent")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help=f"recopy every snippet of {DOC}")
    g.add_argument("--check", action="store_true", help="exit 1 when a snippet differs from its file")
    ap.add_argument("--doc", default=os.path.join(ROOT, DOC), help=argparse.SUPPRESS)  # tests check a stale copy
    args = ap.parse_args()
    with open(args.doc, encoding="utf-8") as f:
        lines = f.read().split("\n")
    problems, count = [], 0
    try:
        found = list(blocks(lines))
    except SnippetError as e:
        print(e, file=sys.stderr)
        return 1
    for i, first, end, path, text, indent in reversed(found):  # from the end: replacing keeps earlier indices valid
        count += 1
        try:
            real = [(indent + l).rstrip() for l in extract(path, text)]
        except SnippetError as e:
            problems.append(f"{DOC}:{i + 1}: {e}")
            continue
        if lines[first:end] != real:
            if args.write:
                lines[first:end] = real
            else:
                problems.append(f"{DOC}:{i + 1}: the snippet of {path} ({text!r}) differs from the file")
    for p in reversed(problems):
        print(p, file=sys.stderr)
    if problems:
        print("recopy with: python3 docs/tools/recipe_snippets.py --write (a missing TEXT: fix its marker)",
              file=sys.stderr)
        return 1
    if args.write:
        tmp = args.doc + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("\n".join(lines))
        os.replace(tmp, args.doc)
        print(f"{DOC}: {count} snippets written")
    else:
        print(f"{DOC}: {count} snippets up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
