#!/usr/bin/env python3
# Owns: the tests that the docs' drift checks can fail: each of code_map.py, param_table.py, recipe_snippets.py and
# prose_names.py run with --check on a deliberately stale copy of its page must exit 1 naming what is stale.
# Not here: the checks of the real pages (ctest Docs.CodeMap, Docs.ParameterTable, Docs.RecipeSnippets).
"""python3 docs/tools/test_docs_tools.py (SILODEM_BINARY: the binary param_table.py runs; default build/silodem)"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

TOOLS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(TOOLS))


def read(rel):
    with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
        return f.read()


def check(tool, text, *extra):
    """(exit status, stderr) of `tool --check` on a copy of a page holding `text`."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "page.md")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        p = subprocess.run([sys.executable, os.path.join(TOOLS, tool), "--check", "--doc", path, *extra],
                           capture_output=True, text=True)
        return p.returncode, p.stderr


def replace_once(text, pattern, repl):
    new, n = re.subn(pattern, repl, text, count=1, flags=re.M)
    assert n == 1, pattern
    return new


class CodeMap(unittest.TestCase):
    def test_the_real_map_passes(self):
        status, err = check("code_map.py", read("docs/HACKING.md"))
        self.assertEqual(status, 0, err)

    def test_a_stale_map_fails_naming_each_file(self):
        text = read("docs/HACKING.md")
        text = replace_once(text, r"^│   │   ├── config\.hpp \(\d+\) .*\n(│   │   │ {30,}.*\n)*", "")  # a file missing
        text = replace_once(text, r"^(│   │   )├── (csv\.hpp .*)$", r"\1├── ghost.hpp (10)  gone\n\1├── \2")  # gone
        text = replace_once(text, r"^(│   │   ├── io\.cpp )\((\d+)\)", lambda m: f"{m.group(1)}({int(m.group(2)) + 20})")
        text = replace_once(text, r"^(│   ├── scalar\.cpp \(\d+\) +).*$", r"\1something else")
        status, err = check("code_map.py", text)
        self.assertEqual(status, 1, err)
        self.assertIn("src/core/config.hpp: missing from the map", err)
        self.assertIn("src/core/ghost.hpp: listed, but no such file", err)
        self.assertRegex(err, r"src/core/io\.cpp: listed with \d+ lines, has \d+")
        self.assertIn("kernels/scalar.cpp: description differs", err)
        _, before = check("code_map.py", read("docs/HACKING.md"))  # the real map's own problems, if any
        new = set(err.splitlines()) - set(before.splitlines())
        self.assertEqual(len([l for l in new if "code map:" in l]), 4, err)

    def test_a_count_off_by_a_few_lines_passes(self):
        text = replace_once(read("docs/HACKING.md"), r"^(│   │   ├── io\.cpp )\((\d+)\)",
                            lambda m: f"{m.group(1)}({int(m.group(2)) + 3})")
        status, err = check("code_map.py", text)
        self.assertEqual(status, 0, err)


class ParameterTable(unittest.TestCase):
    BIN = os.environ.get("SILODEM_BINARY", os.path.join(ROOT, "build", "silodem"))

    def test_the_real_table_passes(self):
        status, err = check("param_table.py", read("docs/MODEL.md"), "--silodem", self.BIN)
        self.assertEqual(status, 0, err)

    def test_a_stale_table_fails_naming_each_key(self):
        text = read("docs/MODEL.md")
        text = replace_once(text, r"^(\| `silo\.width` \| float \| )40 ", r"\g<1>41 ")  # a default changed
        text = replace_once(text, r"^\| `run\.seed` \|.*\n", "")                     # a key missing
        status, err = check("param_table.py", text, "--silodem", self.BIN)
        self.assertEqual(status, 1, err)
        self.assertIn("silo.width: row differs", err)
        self.assertIn("run.seed: missing", err)


class RecipeSnippets(unittest.TestCase):
    def test_the_real_snippets_pass(self):
        status, err = check("recipe_snippets.py", read("docs/HACKING.md"))
        self.assertEqual(status, 0, err)

    def test_a_stale_snippet_fails_naming_its_file(self):
        text = replace_once(read("docs/HACKING.md"), r"int threads, KernelScratch& scratch\);", "KernelScratch& s);")
        status, err = check("recipe_snippets.py", text)
        self.assertEqual(status, 1, err)
        self.assertIn("the snippet of kernels/contact_kernel.hpp ('using ContactKernelFn') differs", err)

    def test_a_marker_naming_no_line_fails(self):
        text = replace_once(read("docs/HACKING.md"), r"\| \{\"neighbor\.skin\", -->", '| {"neighbor.no_such_key", -->')
        status, err = check("recipe_snippets.py", text)
        self.assertEqual(status, 1, err)
        self.assertIn("src/core/config_table.cpp: no line contains '{\"neighbor.no_such_key\",'", err)


class ProseNames(unittest.TestCase):
    def test_the_real_prose_passes(self):
        status, err = check("prose_names.py", read("docs/HACKING.md"))
        self.assertEqual(status, 0, err)

    def test_a_renamed_function_a_moved_file_and_a_wrong_home_fail(self):
        text = read("docs/HACKING.md")
        gone = "fill_with_" + "hookz"  # spelled apart: this file is a source the check reads too
        text = replace_once(text, r"`fill_with_hooks`", f"`{gone}`")                           # renamed
        text = replace_once(text, r"`src/run/fill\.hpp`", "`src/run/filling.hpp`")              # moved
        text = replace_once(text, r"`kick_drift_reset`, `src/engine/integrator\.cpp`",
                            "`kick_drift_reset`, `src/engine/insertion.cpp`")                    # said to live elsewhere
        status, err = check("prose_names.py", text)
        self.assertEqual(status, 1, err)
        self.assertIn(f"`{gone}`: no source names it", err)
        self.assertIn("`src/run/filling.hpp`: no such file", err)
        self.assertIn("`kick_drift_reset` is not in src/engine/insertion.cpp", err)
        self.assertEqual(len(err.strip().splitlines()), 4, err)  # the three, and the hint


if __name__ == "__main__":
    unittest.main(verbosity=1)
