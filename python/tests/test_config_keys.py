"""`silodem config keys [--json]`: every key the parser accepts, with its default, unit, range and meaning,
from the parser's own table: the same keys as a resolved config.toml, the same defaults, and the ranges are
the ones the parser enforces."""

from __future__ import annotations

import json
import re
import subprocess
import tomllib

from conftest import REPO, binary, run_silodem


def keys_json() -> list[dict]:
    return json.loads(run_silodem("config", "keys", "--json").stdout)


def test_keys_match_a_resolved_config(tiny_run):
    keys = keys_json()
    resolved = tomllib.loads((tiny_run / "config.toml").read_text())
    flat = {f"{s}.{k}": v for s, t in resolved.items() for k, v in t.items()}
    assert sorted(k["name"] for k in keys) == sorted(flat)
    given = tomllib.loads((REPO / "configs" / "silo_tiny.toml").read_text())
    given = {f"{s}.{k}" for s, t in given.items() for k in t}
    for k in keys:
        assert k["section"] + "." + k["key"] == k["name"]
        assert k["meaning"] and k["unit"], k["name"]
        assert k["type"] in ("float", "integer", "bool", "string")
        if k["name"] not in given:  # not set by silo_tiny.toml: the run used the default
            assert flat[k["name"]] == k["default"], k["name"]
        if k["type"] in ("float", "integer"):
            assert k["min"] <= k["max"], k["name"]


def test_ranges_are_the_parsers():
    for k in keys_json():
        if k["name"] not in ("contact.e_p", "analysis.bin_width", "run.threads"):
            continue
        too_big = k["max"] * 2 if k["type"] == "float" else int(k["max"]) + 1
        p = subprocess.run([str(binary()), "run", str(REPO / "configs" / "silo_tiny.toml"), "--out", "/nonexistent/x",
                            "--set", f"{k['name']}={too_big}"], capture_output=True, text=True)
        assert p.returncode == 2, (k["name"], p.stderr)
        assert k["name"] in p.stderr


def range_text(k: dict) -> str:
    """A numeric key's range as the parser checks it: an excluded end in a round bracket, "[0, 90)"."""
    return "%s%g, %g%s" % ("(" if k["min_exclusive"] else "[", k["min"], k["max"], ")" if k["max_exclusive"] else "]")


def test_excluded_ends_are_refused_and_shown_so():
    """Each excluded end of a range (silo.hopper_angle < 90) is refused at its bound, with the range written as
    the listing shows it; the listing and the JSON agree on the ends."""
    keys = keys_json()
    excluded = [(k, end) for k in keys for end in ("min", "max") if k.get(end + "_exclusive")]
    assert any(k["name"] == "silo.hopper_angle" and end == "max" for k, end in excluded)
    rows = {line.split()[0]: line for line in run_silodem("config", "keys").stdout.splitlines()[1:]}
    for k, end in excluded:
        assert range_text(k) in rows[k["name"]], rows[k["name"]]
        p = subprocess.run([str(binary()), "run", str(REPO / "configs" / "silo_tiny.toml"), "--out", "/nonexistent/x",
                            "--set", f"{k['name']}={k[end]:g}"], capture_output=True, text=True)
        assert p.returncode == 2, (k["name"], p.stderr)
        assert f"out of range {range_text(k)}" in p.stderr, p.stderr
    for k in keys:
        if k["type"] in ("float", "integer"):
            assert isinstance(k["min_exclusive"], bool) and isinstance(k["max_exclusive"], bool), k["name"]


def test_text_listing():
    out = run_silodem("config", "keys").stdout.splitlines()
    assert out[0].split()[:6] == ["key", "type", "default", "unit", "range", "meaning"]
    assert len(out) == 1 + len(keys_json())
    row = next(line for line in out if line.startswith("silo.orifice_width "))
    assert "14" in row and "[0, 100000]" in row and "orifice" in row


def test_markdown_table():
    """--markdown (docs/MODEL.md's parameter table): one row per key in the table's order, six cells each (a "|"
    in a meaning is escaped, so it does not split its cell), the JSON listing's defaults, units and meanings."""
    lines = run_silodem("config", "keys", "--markdown").stdout.splitlines()
    assert lines[:2] == ["| key | type | default | unit | range | meaning |", "|---|---|---|---|---|---|"]
    keys = keys_json()
    assert len(lines) == 2 + len(keys)
    for line, k in zip(lines[2:], keys):
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        assert len(cells) == 6, line
        name, type_, default, unit, range_, meaning = cells
        assert (name, type_, unit, meaning) == (f"`{k['name']}`", k["type"], k["unit"], k["meaning"])
        if k["type"] in ("float", "integer"):
            assert float(default) == k["default"], k["name"]
            assert range_ == range_text(k), k["name"]
        elif k["type"] == "bool":
            assert default == ("true" if k["default"] else "false") and range_ == "-"
        else:
            assert default == f"`{k['default']}`" and range_ == "-"
    assert any("\\|x\\|" in line for line in lines), "silo.orifice_width's |x| is escaped"
