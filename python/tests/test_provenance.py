"""Provenance: `silodem --version`; every summary.json carries version, git commit, compiler and flags, CPU
model, kernel, threads, host, UTC start time and command line; fields.h5 the build-stable part."""

from __future__ import annotations

import json
import os
import platform
import socket
import subprocess
from datetime import datetime, timedelta, timezone

import h5py
import pytest

from conftest import REPO, binary


def version_lines() -> dict:
    out = subprocess.run([str(binary()), "--version"], capture_output=True, text=True, check=True).stdout
    lines = out.splitlines()
    assert lines[0].startswith("silodem ")
    d = {"version": lines[0].split()[1]}
    for line in lines[1:]:
        k, _, v = line.partition(" ")
        d[k] = v
    return d


def cpu_model() -> str:
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown"


def test_version():
    v = version_lines()
    cmake = (REPO / "CMakeLists.txt").read_text()
    assert f"VERSION {v['version']} " in cmake
    assert v["commit"] == "unknown" or len(v["commit"].removesuffix("-dirty")) == 40
    assert v["compiler"].split()[0] in ("GNU", "Clang")
    assert "flags" in v


def check_summary(s: dict, v: dict, run: bool = True) -> None:
    assert s["version"] == v["version"] and s["git_commit"] == v["commit"] and s["compiler"] == v["compiler"]
    assert s["compiler_flags"] == v["flags"]
    assert s["cpu_model"] == cpu_model()
    assert s["os_kernel"] == f"{platform.system()} {platform.release()}"
    assert s["host"] == socket.gethostname()
    started = datetime.strptime(s["started_utc"], "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=timezone.utc)
    assert timedelta(0) <= datetime.now(timezone.utc) - started < timedelta(hours=2)
    assert s["kernel"]
    if run:
        assert isinstance(s["threads"], int)


def test_run_summary_and_fields(tiny_run):
    v = version_lines()
    s = json.loads((tiny_run / "summary.json").read_text())
    check_summary(s, v)
    assert s["command_line"].split()[1] == "run" and "silo_tiny.toml" in s["command_line"]
    assert str(tiny_run) in s["command_line"]
    with h5py.File(tiny_run / "fields.h5", "r") as f:
        a = {k: (x.decode() if isinstance(x, bytes) else x) for k, x in f.attrs.items()}
    assert a["silodem_version"] == v["version"] and a["git_commit"] == v["commit"] and a["compiler"] == v["compiler"]
    assert a["kernel"] == s["kernel"]
    for k in ("host", "started_utc", "command_line", "cpu_model"):
        assert k not in a, f"{k} would make identical sums give different bytes"


def test_study_summaries(tiny_study):
    v = version_lines()
    for case in ("D6-H20", "D8-H10"):
        m = json.loads((tiny_study / case / "member-000" / "summary.json").read_text())
        check_summary(m, v)
        assert m["command_line"].split()[1] == "run"  # each member is a `silodem run` child
        merged = json.loads((tiny_study / case / "merged" / "summary.json").read_text())
        check_summary(merged, v, run=False)
        assert merged["kernel"] == m["kernel"]
        assert merged["command_line"].split()[1] == "study"
