#!/usr/bin/env python3
# Owns: the check that the names docs/HACKING.md's prose quotes still exist: each `path` it names is a file git
# tracks, each `name` written with a following `file` (`name` (`file`), `name`, `file`, `name` in `file`) is a word
# of that file, and every other quoted code name is a word of some tracked source. `--check` fails naming each.
# Not here: what the names mean (read the prose against the code), the code map and snippets (their own tools).
"""Check that the files and code names docs/HACKING.md's prose quotes in backticks exist.

    python3 docs/tools/prose_names.py --check
"""
import argparse
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOC = "docs/HACKING.md"
SOURCE_ENDINGS = (".cpp", ".hpp", ".py", ".sh", ".cmake", ".txt", ".toml", "CMakeLists.txt", "test-all")
PATH = re.compile(r"^[A-Za-z0-9_.][A-Za-z0-9_./-]*\.(?:cpp|hpp|py|sh|toml|md|cmake|txt)$")
# A code name: snake_case with an underscore, CamelCase, or qualified with ::, optionally called with "()".
NAME = re.compile(r"^(?:[A-Za-z_][A-Za-z0-9_]*::)*[A-Za-z_][A-Za-z0-9_]*(?:\(\))?$")
# `name` (`file` / `name`, `file` / `name` in `file`: the prose says the name lives in that file.
NAME_IN_FILE = re.compile(r"`([^`\s]+)`(?: \(|, | in )`([^`\s]+)`")
# Placeholders the recipes write for what the reader names (kernels/NAME.cpp, NAME_table, fig_x).
PLACEHOLDER = re.compile(r"NAME|DIR|KEY|<|\*|(?:^|_)x$")


def is_code_name(token):
    bare = token.removesuffix("()")
    return bool(NAME.match(token)) and ("_" in bare or "::" in bare or re.search(r"[a-z][A-Z]", bare) is not None)


def prose_lines(text):
    """(line number, line) of the page outside ``` blocks and the generated code map."""
    inside_fence = inside_map = False
    for n, line in enumerate(text.split("\n"), 1):
        if line.startswith("<!-- code-map:begin"):
            inside_map = True
        elif line.startswith("<!-- code-map:end"):
            inside_map = False
        elif line.lstrip().startswith("```"):
            inside_fence = not inside_fence
        elif not inside_fence and not inside_map:
            yield n, line


def tracked_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return out.split()


class Tree:
    def __init__(self, files):
        self.files = set(files)
        self.by_tail = {}
        for f in files:
            for k in range(f.count("/") + 1):
                self.by_tail.setdefault(f.split("/", k)[-1], []).append(f)
        self._words = {}
        self.sources = [f for f in files if f.endswith(SOURCE_ENDINGS)]

    def resolve(self, path):
        """The tracked file a page's path names: itself, under src/, or the one file ending so."""
        for cand in (path, "src/" + path):
            if cand in self.files:
                return cand
        found = self.by_tail.get(path, [])
        return found[0] if len(found) == 1 else None

    def words(self, f):
        if f not in self._words:
            try:
                with open(os.path.join(ROOT, f), encoding="utf-8", errors="replace") as fh:
                    self._words[f] = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", fh.read()))
            except OSError:
                self._words[f] = set()
        return self._words[f]

    def anywhere(self, word):
        return any(word in self.words(f) for f in self.sources)


def last_word(name):
    return name.removesuffix("()").split("::")[-1]


def problems(text, tree):
    out = []
    for n, line in prose_lines(text):
        for m in NAME_IN_FILE.finditer(line):
            name, path = m.group(1), m.group(2)
            f = tree.resolve(path) if PATH.match(path) and not PLACEHOLDER.search(path) else None
            if f and is_code_name(name) and not PLACEHOLDER.search(name) and last_word(name) not in tree.words(f):
                out.append(f"{DOC}:{n}: `{name}` is not in {f}")
        for token in re.findall(r"`([^`\s]+)`", line):
            if PLACEHOLDER.search(token):
                continue
            if PATH.match(token) and "/" in token:
                if tree.resolve(token) is None:
                    out.append(f"{DOC}:{n}: `{token}`: no such file")
            elif is_code_name(token) and not tree.anywhere(last_word(token)):
                out.append(f"{DOC}:{n}: `{token}`: no source names it")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", required=True, help="exit 1 naming each name that is gone")
    ap.add_argument("--doc", default=os.path.join(ROOT, DOC), help=argparse.SUPPRESS)  # tests check a stale copy
    args = ap.parse_args()
    with open(args.doc, encoding="utf-8") as f:
        text = f.read()
    found = problems(text, Tree(tracked_files()))
    for p in found:
        print(p, file=sys.stderr)
    if found:
        print("fix the prose (or the name): each quoted file and name must exist as written", file=sys.stderr)
        return 1
    print(f"{DOC}: every quoted file and code name exists")
    return 0


if __name__ == "__main__":
    sys.exit(main())
