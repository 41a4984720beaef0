# Owns: tests that `silodem figures DIR` draws each kind of study's figures (src/ensemble/study*.cpp makes three:
# the paper's D and H sweeps, [study.sweeps] sweeps, and with [clog] pooled avalanches): a real tiny hopper sweep
# (silo.hopper_angle = 0, 30) gets the hoppers' figures and its sweep's, the clogging study (test_clog_figures.py's)
# the clogging figures and not the hoppers', the paper's tiny study neither; bench/hopper_v_fields.py draws the
# hoppers' figure from the ensembles.
# Not here: each figure's numbers for the paper's kind (test_figures.py), the sweep figures (test_sweeps.py).
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import silodem
from conftest import REPO, python_env, run_silodem
from silodem.clog_figures import FIGURES as CLOGGING
from test_clog_figures import clogging_study  # noqa: F401 (a fixture)
from test_figures import HOPPERS
from test_sweeps import TINY_SWEEP

CASES = {0.0: "D8-H20", 30.0: "sweep-silo.hopper_angle-30"}


@pytest.fixture(scope="module")
def hopper_study(tmp_path_factory) -> Path:
    """test_sweeps's tiny sweep study with silo.hopper_angle swept over 0 (the base case) and 30: ~2 s on 2 cores."""
    d = tmp_path_factory.mktemp("hopper")
    toml = TINY_SWEEP.replace('"contact.mu_p" = [0.8, 0.1, 0.4]', '"silo.hopper_angle" = [0, 30]')
    assert "hopper_angle" in toml
    (d / "hopper.toml").write_text(toml)
    out = d / "out"
    run_silodem("study", str(d / "hopper.toml"), "--out", str(out), "--quiet", "--no-figures", "--jobs", "2")
    return out


def drawn(study: Path) -> set[str]:
    return {p.stem for p in (study / "figures").glob("*.png")}


def member_rates(case_dir: Path) -> list[float]:
    return [json.loads(p.read_text())["discharge_rate"] for p in sorted(case_dir.glob("member-*/summary.json"))]


def test_silodem_figures_draws_a_hopper_sweeps_figures(hopper_study):
    run_silodem("figures", str(hopper_study))
    got = drawn(hopper_study)
    assert set(HOPPERS) <= got
    assert {f"{f}_silo.hopper_angle" for f in ("sweep_rate", "sweep_outlet", "sweep_centreline")} <= got
    assert {"fig3", "fig4", "fig_beverloo"} <= got and not set(CLOGGING[2:]) & got
    flow = silodem.read_csv(hopper_study / "figures" / "fig_hopper_flow.csv")
    assert flow["angle"].tolist() == [0.0, 30.0]
    for angle, case in CASES.items():
        row = flow[flow["angle"] == angle].iloc[0]
        rates = member_rates(hopper_study / case)
        assert len(rates) == 2 and row["members"] == 2
        assert row["discharge_rate"] == pytest.approx(sum(rates) / 2, rel=1e-9)
        assert row["discharge_rate_se"] == pytest.approx(abs(rates[0] - rates[1]) / 2, rel=1e-9)
        v = silodem.load_run(hopper_study / case / "merged").fields["v"]
        lower = v.sel(y=slice(0.0, 30.0)).values
        lower = lower[np.isfinite(lower)]
        assert row["stagnant_fraction"] == pytest.approx(np.mean(lower < 0.1), rel=1e-9)
        assert row["min_speed"] == pytest.approx(lower.min(), rel=1e-9)
    maps = silodem.read_csv(hopper_study / "figures" / "fig_hopper_v.csv")
    v30 = silodem.load_run(hopper_study / CASES[30.0] / "merged").fields["v"]
    m = maps[maps["angle"] == 30.0]
    np.testing.assert_allclose(m["v"].to_numpy(), v30.values.ravel(), rtol=1e-9, equal_nan=True)  # 10 digits
    # Under the 30 degree wall (x = -9.5, y = 0.5: the wall is at y = (9.5 - 4) tan 30 = 3.2 there) no bin is drawn.
    corner = m[(np.abs(m["x"] + 9.5) < 0.6) & (np.abs(m["y"] - 0.5) < 0.6)]
    assert len(corner) > 0 and corner["v"].isna().all()
    # The report shows them: its figures are the declarations'.
    from silodem import figures, report

    page = report.build_html(figures.load_quietly(hopper_study), hopper_study / "figures")
    assert 'id="fig_hopper_v"' in page and 'id="fig_hopper_flow"' in page


def test_a_clogging_study_gets_the_clogging_figures_not_the_hoppers(clogging_study):  # noqa: F811
    # What `silodem figures` draws is render()'s choice (test_clog_figures.py draws this study): every figure whose
    # function gives a Figure; here without drawing, to keep the test short.
    from silodem import figures

    s, _ = clogging_study
    st = figures.load_quietly(s)
    made = {d.name for d in figures.figures_of(st) if d.make(st, {}) is not None}
    assert set(CLOGGING) <= made and not set(HOPPERS) & made


def test_the_papers_study_draws_neither(rendered):
    study, result = rendered
    assert not (set(CLOGGING) | set(HOPPERS)) & drawn(study)
    assert set(HOPPERS) <= set(result["skipped"])


def test_the_bench_script_draws_the_packages_figure_from_ensembles(hopper_study, tmp_path):
    out = tmp_path / "hopper_v.png"
    dirs = [str(hopper_study / CASES[a]) for a in (0.0, 30.0)]
    p = subprocess.run([sys.executable, str(REPO / "bench" / "hopper_v_fields.py"), str(out), *dirs],
                       capture_output=True, text=True, env=python_env(), timeout=120)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = p.stdout.splitlines()
    assert lines[0] == "angle_deg,discharge_rate,se,members,stagnant_fraction,min_speed"
    for line, angle in zip(lines[1:], (0.0, 30.0)):
        fields = line.split(",")
        rates = member_rates(hopper_study / CASES[angle])
        assert float(fields[0]) == angle and int(fields[3]) == 2
        assert math.isclose(float(fields[1]), sum(rates) / 2, rel_tol=1e-3)
    assert len(lines) == 3


def test_a_study_whose_base_case_is_a_hopper_gets_its_map(hopper_study, tmp_path):
    # No sweep of the angle: a study of one hopper (its base case the 30 degree case) draws that one panel.
    import shutil

    from silodem import figures

    s = tmp_path / "one-hopper"
    shutil.copytree(hopper_study / CASES[30.0], s / "D8-H20", ignore=shutil.ignore_patterns("figures"))
    manifest = json.loads((hopper_study / "study.json").read_text())
    del manifest["sweeps"]
    (s / "study.json").write_text(json.dumps(manifest))
    flow = figures.fig_hopper_flow(figures.load_quietly(s), {})
    assert flow is not None and [r[0] for r in flow.rows] == [30.0]
    flat = s.parent / "flat"
    shutil.copytree(s, flat)
    shutil.rmtree(flat / "D8-H20")
    shutil.copytree(hopper_study / CASES[0.0], flat / "D8-H20", ignore=shutil.ignore_patterns("figures"))
    assert figures.fig_hopper_flow(figures.load_quietly(flat), {}) is None, "a flat base is no hopper"
