"""Every figure renders from a tiny study: a PNG, a PDF and the CSV of the plotted points with the columns
`silodem figures` has always written; the CSVs hold the tables' numbers; fits.json; without matplotlib
the CSVs are still written and stderr says what is missing. The shared pieces: sweep_rows, per_value, a
PerSweep family of figures, and every save through the one atomic writer."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import silodem
from silodem import clog_figures, figures
from conftest import python_env
from test_load import parse_csv

EQUI = "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e,v_r,v_hat_r,v_bar_r"
HEADERS = {
    "fig1": "x,y,r,reinserted", "fig2": "H,x_bar,v_o,v_o_se", "fig3": "x,y,v,vx,vy,I,arrow",
    "fig3_v_error": "x,y,v,v_se,v_rel_se",
    "fig4": "D,x_bar,v_o,v_o_se,v_bar_o,v_bar_o_se", "fig5": "D,y,v_bar,v,v_se", "fig6": "y,x_bar,I",
    "fig7": EQUI, "fig8": EQUI + ",v_hat_e_se,v_bar_e_se", "fig9": EQUI + ",v_hat_r_se,v_bar_r_se",
    "fig10": "D,I_star,v_hat_r,v_bar_r", "figS1": EQUI, "figS2": EQUI,
    "fig_beverloo": "D,W,W_se,W_fit", "fig_mu_I": "D,I,mu",
}
CLOGGING = clog_figures.FIGURES
HOPPERS = ("fig_hopper_v", "fig_hopper_flow")
CHAINS = ("fig_block_autocorrelation",)  # a chains study's only (test_chains.py draws it)


def test_every_figure_renders(rendered):
    study, result = rendered
    figs = study / "figures"
    # Every declaration but the per-sweep families (the tiny study has no [study.sweeps]: test_sweeps.py draws them)
    # the clogging figures (no [clog], so no merged/avalanches.csv: skipped; test_clog_figures.py draws them) and
    # the hoppers' (no hopper: skipped; test_study_kinds.py draws them), and the chains' (test_chains.py).
    declared = [d.name for d in figures.FIGURES if isinstance(d, figures.Declared)]
    assert sorted(HEADERS) == sorted(set(declared) - set(CLOGGING) - set(HOPPERS) - set(CHAINS))
    assert [d.name for d in figures.figures_of(figures.load_quietly(study))] == declared
    assert result["skipped"] == list(CLOGGING + HOPPERS + CHAINS) and result["missing"] == ""
    for name in CLOGGING + HOPPERS + CHAINS:
        assert not (figs / f"{name}.csv").exists()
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
    # fig8, fig9: their error bars are the table's standard errors over members.
    for name, cols in (("fig8", ("v_hat_e_se", "v_bar_e_se")), ("fig9", ("v_hat_r_se", "v_bar_r_se"))):
        _, f = parse_csv(figs / f"{name}.csv")
        rows = f[f[:, 0] == 8.0]
        np.testing.assert_allclose(rows[:, -2:], eq[list(cols)], rtol=1e-9, equal_nan=True, err_msg=name)
        assert np.isfinite(rows[:, -2:]).any(), name
    # fig3_v_error: v_se / |v| of the base case's fields_se over the same window as fig3.
    _, rel = parse_csv(figs / "fig3_v_error.csv")
    f = st.base().merged.fields.sel(y=slice(-1.0, 50.0))
    np.testing.assert_allclose(rel[:, 3], f["v_se"].values.ravel(), rtol=1e-9, equal_nan=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        np.testing.assert_allclose(rel[:, 4], rel[:, 3] / rel[:, 2], rtol=1e-9, equal_nan=True)
    assert np.isfinite(rel[:, 4]).sum() > len(rel) // 4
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


def test_sweep_rows_gathers_each_case(rendered):
    """sweep_rows: [value, *columns] for each kept row of each case's table, NaN for an optional column a table
    lacks; a case without the table or a needed column is left out; value= sets a case's value."""
    study, _ = rendered
    st = silodem.load_study(study)
    sw = figures.sweep_rows(st.d_sweep(), "D", "centreline", ["y", "v_bar", "absent"], keep=lambda t: t["y"] >= 0,
                            optional=("absent",))
    assert sw.columns == ["D", "y", "v_bar", "absent"] and sw.values == [6.0, 8.0]
    rows = np.asarray(sw.rows)
    for c in st.d_sweep():
        t = c.table("centreline")
        t = t[t["y"] >= 0]
        mine = rows[rows[:, 0] == c.D]
        np.testing.assert_array_equal(mine[:, 1:3], t[["y", "v_bar"]].to_numpy(dtype=float))
        assert np.isnan(mine[:, 3]).all()
    assert figures.sweep_rows(st.d_sweep(), "D", "centreline", ["y"], needs=("absent",)).values == []
    assert figures.sweep_rows(st.d_sweep(), "D", "no_such_table", ["y"]).rows == []
    by_n = figures.sweep_rows(st.h_sweep(), "N", "centreline", ["y"], value=lambda c: float(c.N))
    assert by_n.columns == ["N", "y"] and by_n.values == [200.0, 400.0]


def test_per_value_draws_one_series_per_value():
    """per_value: one line per value, over exactly that value's rows (and `where`; within `tol` when given), in
    each_value's colour and marker, labelled label(value); a value without a finite point draws nothing."""
    plt = pytest.importorskip("matplotlib.pyplot")
    d = {"k": np.array([1.0, 1.0, 2.0, 2.0, 2.0, 3.0]), "x": np.arange(6.0), "y": np.array([1, 2, 3, 4, 5, np.nan])}
    fig, ax = plt.subplots()
    assert figures.per_value(ax, d, "k", [1.0, 2.0, 3.0], "x", "y", label=lambda v: f"k={v:g}")
    styles = figures.each_value([1.0, 2.0, 3.0])
    assert [ln.get_label() for ln in ax.lines] == ["k=1", "k=2"]
    for ln, (v, colour, marker) in zip(ax.lines, styles):
        np.testing.assert_array_equal(ln.get_xdata(), d["x"][d["k"] == v])
        assert ln.get_color() == colour and ln.get_marker() == marker
    fig2, ax2 = plt.subplots()
    figures.per_value(ax2, d, "k", [2.0 + 1e-9], "x", "y", where=d["x"] > 2.5, tol=1e-6)
    np.testing.assert_array_equal(ax2.lines[0].get_xdata(), [3.0, 4.0])
    assert not figures.per_value(ax2, d, "k", [7.0], "x", "y")
    plt.close(fig)
    plt.close(fig2)


def test_per_sweep_family_expands_to_named_files(rendered, tmp_path, monkeypatch):
    """A PerSweep declaration: one figure per sweep, files <name>_<sweep>.{csv,png,pdf}, its caption in
    report.html; --only takes the family's name."""
    from silodem import report

    study, _ = rendered
    s = tmp_path / "s"
    shutil.copytree(study, s, ignore=shutil.ignore_patterns("figures"))

    def rate_against(st, fits, sweep):
        sw = figures.sweep_rows(st.d_sweep(), "D", "outlet_velocity", ["x_bar", "v_o"])

        def draw(plt, d):
            fig, ax = plt.subplots()
            figures.per_value(ax, d, "D", sw.values, "x_bar", "v_o", label=figures.dlabel)
            ax.set_title(sweep)
            return fig

        return figures.Figure(sw.columns, sw.rows, draw)

    family = figures.PerSweep("fig_sweep", "Outlet profile for sweep {sweep}.", rate_against,
                              sweeps=lambda st: ["mu_p", "e_n"])
    monkeypatch.setattr(figures, "FIGURES", [*figures.FIGURES, family])
    st = silodem.load_study(s)
    assert [f.name for f in figures.figures_of(st)][-2:] == ["fig_sweep_mu_p", "fig_sweep_e_n"]
    r = figures.render(s, only=["fig_sweep"])
    assert sorted(Path(p).name for p in r["png"]) == ["fig_sweep_e_n.png", "fig_sweep_mu_p.png"]
    assert (s / "figures" / "fig_sweep_mu_p.csv").read_text() == (s / "figures" / "fig_sweep_e_n.csv").read_text()
    assert (s / "figures" / "fig_sweep_mu_p.csv").read_text().startswith("D,x_bar,v_o\n")
    assert not (s / "figures" / "fig2.png").exists()
    text = report.build_html(st, s / "figures")
    assert "Outlet profile for sweep mu_p. Data: <code>figures/fig_sweep_mu_p.csv</code>" in text


def test_every_save_goes_through_the_atomic_writer(rendered, tmp_path, monkeypatch):
    """Each file render writes (CSV, PNG, PDF, fits.json) is fsynced; a save that fails leaves the previous
    file and no temporary file."""
    study, _ = rendered
    s = tmp_path / "s"
    shutil.copytree(study, s, ignore=shutil.ignore_patterns("figures"))
    synced = []
    real_fsync = os.fsync
    monkeypatch.setattr(figures.os, "fsync", lambda fd: (synced.append(os.readlink(f"/proc/self/fd/{fd}")),
                                                         real_fsync(fd)))
    figures.render(s, only=["fig2"])
    assert sorted(Path(p).name.split(".tmp.")[0] for p in synced) == ["fig2.csv", "fig2.pdf", "fig2.png", "fits.json"]
    target = s / "figures" / "fig2.png"
    before = target.read_bytes()

    def fails(out):
        out.write(b"half a picture")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space left"):
        figures.write_atomic(target, fails)
    assert target.read_bytes() == before
    assert sorted(p.name for p in (s / "figures").iterdir() if ".tmp." in p.name) == []
