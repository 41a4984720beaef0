#!/usr/bin/env python3
# Owns: the code map of docs/HACKING.md (between its code-map markers), generated from the files themselves: every
# file git tracks, its line count, and what it owns (the headline of its `Owns:` header line, else of its first
# comment or docstring; a file listed in FIXED, one that cannot say it in a header, gets that line instead).
# `--write` regenerates the section, `--check` fails on drift. Not here: the map's prose around the markers, the
# parameter table (param_table.py), the recipes' code (recipe_snippets.py).
"""Generate or check the code map of docs/HACKING.md.

    python3 docs/tools/code_map.py --write   # regenerate the section between the markers
    python3 docs/tools/code_map.py --check   # exit 1 naming each file missing, gone, miscounted or redescribed
"""
import argparse
import fnmatch
import os
import re
import subprocess
import sys
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOC = "docs/HACKING.md"
BEGIN = "<!-- code-map:begin (generated: python3 docs/tools/code_map.py --write; do not edit by hand) -->"
END = "<!-- code-map:end -->"
COUNT_TOLERANCE = 5   # [lines] --check accepts a listed count this far from the file's
DESC_COLUMN = 47      # [characters] where descriptions start
WIDTH = 118           # [characters] descriptions wrap before this column
ROOT_NAME = "silodem/"
HEADLINE_WORDS = 5    # a description runs at least this many words before it stops at a ":", ";", "." or "?"
ABBREVIATIONS = {"Fig", "Figs", "e.g", "i.e", "vs", "cf", "Eq", "Sec"}  # a "." after these ends no sentence

# Files that cannot say what they own in a header (binary, data read verbatim, Markdown pages): their description
# here, by path or glob, first match wins. --check names a pattern that matches no file.
FIXED = [
    ("docs/figures/fig1.png", "Fig. 1: snapshot, reinserted grains green"),
    ("docs/figures/fig1_monodisperse.png", "the monodisperse study: snapshot of the crystallised pile (D = 14, H = 100)"),
    ("docs/figures/fig3_monodisperse.png", "the monodisperse study: Fig. 3's |v| and I maps (D = 14, H = 100)"),
    ("docs/figures/sweep_rate_contact.mu_r.png", "the reduced rolling sweep: discharge rate against mu_r"),
    ("docs/figures/sweep_stagnant_contact.mu_r.png", "the reduced rolling sweep: stagnant zones' angle, foot, edges"),
    ("docs/figures/sweep_avalanche_contact.mu_r_D4.png", "clogging against mu_r at D = 4: mean avalanche size"),
    ("docs/figures/sweep_avalanche_contact.mu_r_D5.png", "clogging against mu_r at D = 5: mean avalanche size"),
    ("docs/figures/fig2.png", "Fig. 2: v_o(x_bar) for each H"),
    ("docs/figures/fig3.png", "Fig. 3: |v| with flow direction; log I"),
    ("docs/figures/fig4.png", "Fig. 4: v_o and v_bar_o against x_bar for each D"),
    ("docs/figures/fig5.png", "Fig. 5: v_bar(y) on the centreline"),
    ("docs/figures/fig6.png", "Fig. 6: I(x_bar) at several heights"),
    ("docs/figures/fig7.png", "Fig. 7: h_e and v_e for I* = 0.0015, 0.1, 0.3"),
    ("docs/figures/fig8.png", "Fig. 8: v_hat_e and v_bar_e"),
    ("docs/figures/fig9.png", "Fig. 9: v_hat_r(x_bar), v_bar_r insets"),
    ("docs/figures/fig10.png", "Fig. 10: v_hat_r at x_bar = 0 against I*"),
    ("docs/figures/fig_beverloo.png", "mass discharge rate W(D) with the Beverloo fit"),
    ("docs/figures/fig_mu_I.png", "mu against I"),
    ("docs/figures/figS1.png", "Fig. S1: v_hat_r, v_bar_r for I* = 0.0025, 0.005, 0.01"),
    ("docs/figures/figS2.png", "Fig. S2: v_hat_r, v_bar_r for I* = 0.05 .. 0.25"),
    ("docs/figures/sweep_rate_contact.mu_p.png", "the friction sweep: discharge rate against mu_p"),
    ("docs/figures/sweep_outlet_contact.mu_p.png", "the friction sweep: v_o / v_o(0) against x_bar per mu_p"),
    ("docs/figures/sweep_centreline_contact.mu_p.png", "the friction sweep: centreline v(y) and I(y) per mu_p"),
    ("docs/figures/fig_hopper_v.png", "the hopper sweep: |v| at D = 10 for angles 0, 30, 45, 60 (funnel to mass flow)"),
    ("docs/figures/fig_avalanche_sizes.png", "the clogging study: P(S >= s) of the avalanche sizes per D"),
    ("docs/figures/fig_mean_avalanche.png", "the clogging study: mean avalanche size against D"),
    ("docs/ANALYSIS.md", "the analysis stage, its files and columns, the figures, ParaView files"),
    ("docs/HACKING.md", "this page"),
    ("docs/MODEL.md", "the model, the numerics, the analysis definitions, every config key"),
    ("docs/PERFORMANCE.md", "kernels, benchmarks, LAMMPS comparisons"),
    ("README.md", "what the tool does, quick start, outputs, commands, summaries"),
    ("python/README.md", "the Python package: loaders, figures, fits, report, compare"),
    ("LICENSE", "MIT"),
    ("CITATION.cff", "how to cite silodem and the paper"),
    (".gitignore", "build folders and run outputs"),
    ("python/.gitignore", "Python caches"),
    ("bench/lammps/flow_D14.restart", "LAMMPS restart of the flowing D = 14 silo"),
    ("bench/lammps/in.fill", "LAMMPS deck: fill"),
    ("bench/lammps/in.silo", "LAMMPS deck: discharge"),
    ("tests/fuzz/corpus_checkpoint/*", "seed input of fuzz_checkpoint"),
    ("tests/fuzz/corpus_config/*", "seed input of fuzz_config"),
]


def repo_files():
    """Every file git tracks (staged included) that exists; outside a clone, every file but build folders. Untracked
    files are left out, so a scratch file does not fail the check: `git add` a new file before --write."""
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files", "-z", "--cached"],
                             check=True, capture_output=True).stdout.decode()
        names = {n for n in out.split("\0") if n}
    except (OSError, subprocess.CalledProcessError):  # not a clone, or no git: walk, skipping what .gitignore says
        names = set()
        for d, subdirs, files in os.walk(ROOT):
            ignored = ignore_patterns(d)
            subdirs[:] = [s for s in subdirs if s != ".git" and not any(
                fnmatch.fnmatchcase(s + "/", p) or fnmatch.fnmatchcase(s, p) for p in ignored)]
            names.update(os.path.relpath(os.path.join(d, f), ROOT) for f in files
                         if f != ".git" and not any(fnmatch.fnmatchcase(f, p) for p in ignored))
    return sorted(n for n in names if os.path.isfile(os.path.join(ROOT, n)))


def ignore_patterns(folder):
    """The patterns of every .gitignore from the root down to `folder` (each line a name pattern, "dir/" a folder;
    enough for this repository's .gitignore files, not git's whole syntax)."""
    patterns, rel = [], os.path.relpath(folder, ROOT)
    parts = [] if rel == "." else rel.split(os.sep)
    for depth in range(len(parts) + 1):
        path = os.path.join(ROOT, *parts[:depth], ".gitignore")
        if os.path.isfile(path):
            with open(path, encoding="utf-8") as f:
                patterns += [l.strip().lstrip("/") for l in f if l.strip() and not l.startswith("#")]
    return patterns


def read_text(path):
    """The file's text, or None for a binary file (a NUL byte, or not UTF-8)."""
    with open(os.path.join(ROOT, path), "rb") as f:
        data = f.read()
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def line_count(text):
    return text.count("\n") + (0 if text == "" or text.endswith("\n") else 1)


def headline(text):
    """The text up to its first ": ", "; " or ". " outside brackets and backquotes that ends at least
    HEADLINE_WORDS words: what the file owns, without the detail that follows (the file's header has that)."""
    text = " ".join(text.split())
    depth, quoted = 0, False
    for i, ch in enumerate(text):
        if ch == "`":
            quoted = not quoted
        elif quoted:
            continue
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth = max(0, depth - 1)
        elif depth == 0 and ch in ":;.?" and text[i + 1 : i + 2] == " " and len(text[:i].split()) >= HEADLINE_WORDS:
            if ch == "." and text[:i].split()[-1] in ABBREVIATIONS:
                continue
            return text[:i]
    return text.rstrip(".")


def leading_comment(path, lines):
    """The first comment block (after a shebang) as one string, without comment markers."""
    marker = "//" if os.path.splitext(path)[1] in (".cpp", ".hpp", ".h", ".c") else "#"
    out = []
    for line in lines:
        if not out and line.startswith("#!"):
            continue
        m = re.match(r"^\s*(" + marker + r")\s?(.*)$", line)
        if not m or (out and m.group(2).strip() == ""):
            break
        out.append(m.group(2))
    return " ".join(out).strip()


def describe(path, text):
    """What the file owns, from the file when it says so, else FIXED; None when neither has it."""
    for pattern, desc in FIXED:
        if fnmatch.fnmatchcase(path, pattern):
            return desc
    if text is None:
        return None
    lines = text.splitlines()[:12]
    comment = leading_comment(path, lines)
    m = re.search(r"Owns:\s*(.*?)(?:\s*Not here:.*)?$", comment)
    if m and m.group(1):
        return headline(m.group(1))
    if path.endswith(".py"):
        m = re.match(r'\s*(?:#[^\n]*\n\s*)*[rR]?"""(.*?)(?:\n\s*\n|""")', text, re.S)
        if m and m.group(1).strip():
            return headline(m.group(1))
    if comment:
        name = os.path.basename(path)
        comment = re.sub(r"^" + re.escape(name) + r"\s*(--|:)\s*", "", comment)
        return headline(comment)
    return None


def collect():
    """{path: (count or None, description or None)} for every file."""
    entries = {}
    for path in repo_files():
        text = read_text(path)
        entries[path] = (None if text is None else line_count(text), describe(path, text))
    return entries


def render(entries):
    """The code map as the lines of a ```text block."""
    tree = {}
    for path in entries:
        node = tree
        parts = path.split("/")
        for part in parts[:-1]:
            node = node.setdefault(part + "/", {})
        node[parts[-1]] = path

    out = ["```text", ROOT_NAME]

    def walk(node, prefix):
        names = sorted(n for n in node if n.endswith("/")) + sorted(n for n in node if not n.endswith("/"))
        for i, name in enumerate(names):
            last = i == len(names) - 1
            head = prefix + ("└── " if last else "├── ")
            more = prefix + ("    " if last else "│   ")
            if name.endswith("/"):
                out.append(head + name)
                walk(node[name], more)
                continue
            count, desc = entries[node[name]]
            label = head + name + ("" if count is None else f" ({count})")
            if not desc:
                out.append(label)
                continue
            column = max(DESC_COLUMN, len(label) + 2)
            body = textwrap.wrap(desc, max(40, WIDTH - column), break_on_hyphens=False)
            out.append(label.ljust(column) + body[0])
            for cont in body[1:]:
                out.append(more.ljust(column) + cont)

    walk(tree, "")
    out.append("```")
    return out


ENTRY = re.compile(r"^(?P<prefix>(?:[│ ]   )*)[├└]── (?P<name>\S+?)(?: \((?P<count>\d+)\))?(?: {2,}(?P<desc>\S.*))?$")


def parse(block):
    """{path: (count or None, description or None)} from a rendered map (the inverse of render)."""
    entries, stack, last = {}, [], None
    for line in block:
        m = ENTRY.match(line)
        if not m:
            if last is not None and line.strip() and not line.startswith("```") and line != ROOT_NAME:
                count, desc = entries[last]
                entries[last] = (count, ((desc or "") + " " + line.lstrip("│ ")).strip())
            continue
        depth = len(m.group("prefix")) // 4
        del stack[depth:]
        name = m.group("name")
        if name.endswith("/"):
            stack.append(name)
            last = None
            continue
        last = "".join(stack) + name
        entries[last] = (int(m.group("count")) if m.group("count") else None, m.group("desc"))
    return entries


def split_doc(text):
    lines = text.split("\n")
    try:
        b, e = lines.index(BEGIN), lines.index(END)
    except ValueError:
        sys.exit(f"{DOC}: the markers {BEGIN!r} and {END!r} are missing")
    if e < b:
        sys.exit(f"{DOC}: the end marker comes before the begin marker")
    return lines[: b + 1], lines[b + 1 : e], lines[e:]


def write():
    path = os.path.join(ROOT, DOC)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    for _ in range(3):  # the map lists HACKING.md's own count: settle it
        head, _, tail = split_doc(text)
        new = "\n".join(head + render(collect_with(DOC, text)) + tail)
        if new == text:
            break
        text = new
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)
    print(f"{DOC}: code map of {len(collect())} files written")


def collect_with(doc, doc_text):
    entries = collect()
    count, desc = entries.get(doc, (None, None))
    entries[doc] = (line_count(doc_text), desc)
    return entries


def check(doc_path):
    with open(doc_path, encoding="utf-8") as f:
        _, block, _ = split_doc(f.read())
    listed, actual = parse(block), collect()
    problems = []
    for path in sorted(set(actual) - set(listed)):
        problems.append(f"{path}: missing from the map")
    for path in sorted(set(listed) - set(actual)):
        problems.append(f"{path}: listed, but no such file")
    for path in sorted(set(actual) & set(listed)):
        (lc, ld), (ac, ad) = listed[path], actual[path]
        if (lc is None) != (ac is None) or (ac is not None and abs(lc - ac) > COUNT_TOLERANCE):
            problems.append(f"{path}: listed with {lc} lines, has {ac}")
        if " ".join((ld or "").split()) != " ".join((ad or "").split()):
            problems.append(f"{path}: description differs from the file's header ({ad!r})")
    for path, (_, desc) in sorted(actual.items()):
        if desc is None:
            problems.append(f"{path}: says nothing it owns (add an `Owns:` header, or a FIXED row in code_map.py)")
    for pattern, _ in FIXED:
        if not any(fnmatch.fnmatchcase(p, pattern) for p in actual):
            problems.append(f"code_map.py FIXED: {pattern} matches no file")
    for p in problems:
        print(f"{DOC} code map: {p}", file=sys.stderr)
    if problems:
        print(f"{len(problems)} problem(s); regenerate with: python3 docs/tools/code_map.py --write", file=sys.stderr)
        return 1
    print(f"{DOC}: code map up to date ({len(actual)} files)")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help=f"regenerate the code map in {DOC}")
    g.add_argument("--check", action="store_true", help="exit 1 when the map has drifted from the files")
    ap.add_argument("--doc", default=os.path.join(ROOT, DOC), help=argparse.SUPPRESS)  # tests check a stale copy
    args = ap.parse_args()
    if args.write:
        write()
        return 0
    return check(args.doc)


if __name__ == "__main__":
    sys.exit(main())
