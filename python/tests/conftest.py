"""Shared fixtures: one real tiny run and one real tiny study, made once per session by the silodem binary.

The binary is $SILODEM_BINARY, else build/silodem under the repository root. A missing binary fails every
test that needs it (never a silent skip). Run from the repository root with Debian's interpreter:
    /usr/bin/python3 -m pytest python/tests
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PYTHON_DIR = REPO / "python"
if str(PYTHON_DIR) not in sys.path:
    sys.path.insert(0, str(PYTHON_DIR))

# A study of the tiny silo (W = 20): D sweep {6, 8} at H = 20 (N = 400), H sweep {10, 20} at D = 8;
# 2 members of 15000 transient (the first grain leaves ~1.8 time units after opening) and 8000 recorded
# steps, sampled every 25 (320 samples). About 10 s on 2 cores.
TINY_STUDY = """
[study]
runs = 2
steps = 8000
orifice_widths = [6, 8]
orifice_sweep_height = 20
heights = [10, 20]
particle_counts = [200, 400]
height_sweep_orifice = 8
snapshots_per_member = 1

[silo]
width = 20.0
exit_depth = 2.0

[fill]
min_steps = 5000
ke_threshold = 1e-4

[run]
seed = 7
transient_steps = 15000

[analysis]
sample_every = 25
"""
TINY_CASES = {"D6-H20": (6.0, 20.0, 400), "D8-H20": (8.0, 20.0, 400), "D8-H10": (8.0, 10.0, 200)}


def binary() -> Path:
    env = os.environ.get("SILODEM_BINARY")
    exe = Path(env) if env else REPO / "build" / "silodem"
    if not exe.is_file() or not os.access(exe, os.X_OK):
        pytest.fail(f"silodem binary not found at {exe} (build it, or set SILODEM_BINARY)", pytrace=False)
    return exe


def run_silodem(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    p = subprocess.run([str(binary()), *args], capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        pytest.fail(f"silodem {' '.join(args)} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}", pytrace=False)
    return p


def python_env(extra_path: list[str] | None = None) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([*(extra_path or []), str(PYTHON_DIR)])
    env.setdefault("MPLCONFIGDIR", "/tmp/silodem-mplconfig")
    return env


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "run"
    run_silodem("run", str(REPO / "configs" / "silo_tiny.toml"), "--out", str(out))
    return out


@pytest.fixture(scope="session")
def tiny_study(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("study")
    (d / "tiny-study.toml").write_text(TINY_STUDY)
    out = d / "out"
    run_silodem("study", str(d / "tiny-study.toml"), "--out", str(out), "--quiet", "--no-figures")
    return out


@pytest.fixture(scope="session")
def rendered(tiny_study):
    """The tiny study's figures, drawn once in this process."""
    from silodem import figures

    result = figures.render(tiny_study)
    return tiny_study, result
