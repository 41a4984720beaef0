"""Every figure renders from a tiny study: a PNG, a PDF and the CSV of the plotted points with the columns
`silodem figures` has always written; the CSVs hold the tables' numbers; fits.json; without matplotlib
the CSVs are still written and stderr says what is missing."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import silodem
from silodem import figures
from conftest import python_env
from test_load import parse_csv

EQUI = "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e,v_r,v_hat_r,v_bar_r"
HEADERS = {
    "fig1": "x,y,r,reinserted", "fig2": "H,x_bar,v_o,v_o_se", "fig3": "x,y,v,vx,vy,I,arrow",
    "fig4": "D,x_bar,v_o,v_o_se,v_bar_o,v_bar_o_se", "fig5": "D,y,v_bar,v,v_se", "fig6": "y,x_bar,I",
    "fig7": EQUI, "fig8": EQUI, "fig9": EQUI, "fig10": "D,I_star,v_hat_r,v_bar_r", "figS1": EQUI, "figS2": EQUI,
    "fig_beverloo": "D,W,W_se,W_fit", "fig_mu_I": "D,I,mu",
}


def test_every_figure_renders(rendered):
    study, result = rendered
    figs = study / "figures"
    assert sorted(HEADERS) == sorted(figures.NAMES)
    assert result["skipped"] == [] and result["missing"] == ""
    for name, header in HEADERS.items():
        png, pdf, csv = (figs / f"{name}.{e}" for e in ("png", "pdf", "csv"))
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert png.stat().st_size > 10000, f"{name}.png is suspiciously small"
        assert pdf.read_bytes()[:5] == b"%PDF-", name
        assert csv.read_text().splitlines()[0] == header, name
        assert len(csv.read_text().splitlines()) > 1, f"{name}.csv has no rows"


def test_csvs_hold_the_tables(rendered):
    study, _ = rendered
    st = silodem.load_study(study)
    figs = study / "figures"
    _, fig4 = parse_csv(figs / "fig4.csv")
    for c in st.d_sweep():
        t = c.table("outlet_velocity")
        rows = fig4[fig4[:, 0] == c.D]
        np.testing.assert_allclose(rows[:, 1:], t[["x_bar", "v_o", "v_o_se", "v_bar_o", "v_bar_o_se"]], rtol=1e-9)
    _, fig2 = parse_csv(figs / "fig2.csv")
    assert sorted(set(fig2[:, 0])) == [c.H for c in st.h_sweep()]
    _, fig7 = parse_csv(figs / "fig7.csv")
    assert sorted(set(fig7[:, 0])) == [6.0, 8.0]
    eq = st["D8-H20"].table("equi_inertial")
    rows = fig7[fig7[:, 0] == 8.0]
    np.testing.assert_allclose(rows[:, 3], eq["h_e"], rtol=1e-9, equal_nan=True)
    # fig3: the base case's bins with -1 <= y <= 50, arrows on the even lattice.
    _, fig3 = parse_csv(figs / "fig3.csv")
    field = st.base().table("field")
    assert len(fig3) == int(((field["y"] >= -1) & (field["y"] <= 50)).sum())
    # fig_beverloo: the fitted curve at each D is the fits.json law.
    fj = json.loads((figs / "fits.json").read_text())
    _, bev = parse_csv(figs / "fig_beverloo.csv")
    C, k = fj["beverloo"]["params"]["C"], fj["beverloo"]["params"]["k"]
    np.testing.assert_allclose(bev[:, 3], C * (bev[:, 0] - k) ** 1.5, rtol=1e-9)
    np.testing.assert_allclose(bev[:, 1], fj["beverloo"]["points"]["W"], rtol=1e-9)
    assert set(fj["outlet_profile"]["cases"]) == {"D6-H20", "D8-H20"}


def test_command_line(rendered, tmp_path):
    """`python3 -m silodem.figures DIR` (what `silodem figures` runs) with one figure."""
    study, _ = rendered
    s = tmp_path / "s"
    shutil.copytree(study, s, ignore=shutil.ignore_patterns("figures"))
    p = subprocess.run([sys.executable, "-m", "silodem.figures", str(s), "--only", "fig2"], capture_output=True,
                       text=True, env=python_env())
    assert p.returncode == 0, p.stderr
    assert "1 PNGs" in p.stdout
    assert (s / "figures" / "fig2.png").exists() and (s / "figures" / "fits.json").exists()
    assert (s / "figures" / "fig2.csv").read_text() == (study / "figures" / "fig2.csv").read_text()


def test_without_matplotlib_writes_the_csvs(rendered, tmp_path):
    study, _ = rendered
    s = tmp_path / "s"
    shutil.copytree(study, s, ignore=shutil.ignore_patterns("figures"))
    block = tmp_path / "block" / "matplotlib"
    block.mkdir(parents=True)
    (block / "__init__.py").write_text("raise ImportError('matplotlib blocked by the test')\n")
    p = subprocess.run([sys.executable, "-m", "silodem.figures", str(s)], capture_output=True, text=True,
                       env=python_env([str(block.parent)]))
    assert p.returncode == 1, p.stderr
    assert "matplotlib" in p.stderr and "python3-matplotlib" in p.stderr and "CSVs" in p.stderr
    for name in HEADERS:
        assert (s / "figures" / f"{name}.csv").read_text() == (study / "figures" / f"{name}.csv").read_text()
        assert not (s / "figures" / f"{name}.png").exists()
    assert (s / "figures" / "fits.json").exists()


def test_missing_table_skips_that_figure(rendered, tmp_path, capsys):
    study, _ = rendered
    s = tmp_path / "s"
    shutil.copytree(study, s, ignore=shutil.ignore_patterns("figures"))
    for c in s.glob("D*-H*"):
        (c / "merged" / "tables" / "equi_inertial.csv").unlink()
    r = figures.render(s, only=["fig7", "fig10", "fig2"])
    assert r["skipped"] == ["fig7", "fig10"]
    assert "fig7 skipped" in capsys.readouterr().err
    assert (s / "figures" / "fig2.png").exists() and not (s / "figures" / "fig7.png").exists()
