# Owns: tests of silodem.sweeps on a real tiny sweep study (a mu_p sweep made by the silodem binary once per module):
# the swept key as a dimension, every variable equal to its case's files, the fallback without study.json, skips; the
# sweep figures (figures/sweeps.py, PerSweep declarations) against the loader, and in the report.
# Not here: the study's D and H cases (test_load.py), the C++ side of the sweeps (tests/ensemble/test_sweeps.cpp).
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import silodem
from conftest import run_silodem
from silodem import data

# The tiny silo of conftest's TINY_STUDY with no D or H sweep but its base case D8-H20 (mu_p = 0.4), and mu_p swept
# over 0.8, 0.1, 0.4 (listed unsorted: the loader sorts; 0.4 is the base case itself). 2 members each, ~15 s on 2 cores.
TINY_SWEEP = """
[study]
runs = 2
steps = 8000
orifice_widths = []
orifice_sweep_height = 20
heights = [20]
particle_counts = [400]
height_sweep_orifice = 8
snapshots_per_member = 0

[study.sweeps]
"contact.mu_p" = [0.8, 0.1, 0.4]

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
KEY = "contact.mu_p"
CASES = {0.1: "sweep-contact.mu_p-0.1", 0.4: "D8-H20", 0.8: "sweep-contact.mu_p-0.8"}


@pytest.fixture(scope="module")
def sweep_study(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("sweep")
    (d / "sweep.toml").write_text(TINY_SWEEP)
    out = d / "out"
    run_silodem("study", str(d / "sweep.toml"), "--out", str(out), "--quiet", "--no-figures", "--jobs", "2")
    return out


def test_the_swept_key_is_a_dimension_with_each_values_case(sweep_study):
    ds = silodem.load_sweep(sweep_study, KEY)
    assert ds[KEY].values.tolist() == [0.1, 0.4, 0.8]
    assert ds["case"].values.tolist() == [CASES[v] for v in (0.1, 0.4, 0.8)]
    assert ds["label"].values.tolist() == ["0.1", "0.4", "0.8"]
    assert ds.attrs["base"] == 0.4 and ds.attrs["base_case"] == "D8-H20"
    assert ds["D"].values.tolist() == [8.0] * 3 and ds["N"].values.tolist() == [400.0] * 3
    assert ds["members"].values.tolist() == [2, 2, 2]
    for name in ("discharge_rate", "v_o", "centreline_I", "v", "I", "member_discharge_rate"):
        assert ds[name].dims[0] == KEY, name
    assert silodem.sweep_keys(sweep_study) == [KEY]
    assert list(silodem.load_sweeps(sweep_study)) == [KEY]


def test_every_variable_is_its_cases_files(sweep_study):
    ds = silodem.load_sweep(sweep_study, KEY)
    for value, case in CASES.items():
        one = ds.sel({KEY: value})
        merged = data.load_run(sweep_study / case / "merged")
        s = merged.summary
        for k in ("discharge_rate", "discharge_rate_se", "discharge_mass_rate", "discharge_mass_rate_se"):
            assert float(one[k]) == pytest.approx(s[k], rel=0, abs=0), (case, k)
        members = [json.loads((sweep_study / case / f"member-{k:03d}" / "summary.json").read_text())["discharge_rate"]
                   for k in range(2)]
        np.testing.assert_array_equal(one["member_discharge_rate"].values, members)
        ov = merged.tables["outlet_velocity"]
        got = one["v_o"].sel(x_bar=ov["x_bar"].to_numpy()).values
        np.testing.assert_array_equal(got, ov["v_o"].to_numpy(dtype=float))
        cl = merged.tables["centreline"]
        got = one["centreline_I"].sel(y=cl["y"].to_numpy()).values
        np.testing.assert_array_equal(got, cl["I"].to_numpy(dtype=float))
        v = one["v"].sel(y=merged.fields["y"], x=merged.fields["x"]).values
        np.testing.assert_array_equal(v, merged.fields["v"].values)
    # The three cases really differ (another mu_p is another flow), and grains left in each.
    assert np.all(ds["discharge_rate"].values > 0)
    assert not np.allclose(ds["v"].isel({KEY: 0}), ds["v"].isel({KEY: 2}), equal_nan=True)


def test_without_study_json_the_sweep_folders_are_read(sweep_study, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles", "member-*"))
    (copy / "study.json").unlink()
    ds = silodem.load_sweep(copy, KEY)
    assert ds[KEY].values.tolist() == [0.1, 0.8]  # the base's own value is the base case: no sweep folder
    assert ds.attrs["base"] is None
    assert np.isnan(ds["D"].values).all()


def test_unmerged_values_are_skipped_and_unknown_keys_refused(sweep_study, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles"))
    shutil.rmtree(copy / CASES[0.8] / "merged")
    with pytest.warns(UserWarning, match="0.8"):
        ds = silodem.load_sweep(copy, KEY)
    assert ds[KEY].values.tolist() == [0.1, 0.4]
    assert ds.attrs["skipped"] == ["0.8"]
    with pytest.raises(KeyError, match="contact.mu_w"):
        silodem.load_sweep(copy, "contact.mu_w")
    with pytest.raises(silodem.MissingFileError):
        silodem.load_sweep(tmp_path / "nowhere", KEY)
    (copy / "study.json").write_text("{\"sweeps\": 3")
    with pytest.raises(silodem.CorruptFileError):
        silodem.sweep_keys(copy)


def test_sweep_figures_write_csv_png_pdf_of_the_loaded_sweep(sweep_study, tmp_path):
    from silodem import figures

    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles", "member-*.tmp"))
    families = ["sweep_rate", "sweep_outlet", "sweep_centreline"]
    r = figures.render(copy, only=families)
    names = [f"{f}_{KEY}" for f in families]
    for ext in ("csv", "png", "pdf"):
        assert sorted(Path(p).name for p in r[ext]) == sorted(f"{n}.{ext}" for n in names), ext
        for n in names:
            assert (copy / "figures" / f"{n}.{ext}").stat().st_size > 0
    ds = silodem.load_sweep(copy, KEY)
    rate = silodem.read_csv(copy / "figures" / f"sweep_rate_{KEY}.csv")
    assert rate["value"].tolist() == [0.1, 0.4, 0.8]
    np.testing.assert_allclose(rate["discharge_rate"], ds["discharge_rate"].values, rtol=1e-9)
    np.testing.assert_allclose(rate["discharge_rate_se"], ds["discharge_rate_se"].values, rtol=1e-9)
    outlet = silodem.read_csv(copy / "figures" / f"sweep_outlet_{KEY}.csv")
    centre = outlet[outlet["x_bar"] == 0.0]
    assert len(centre) == 3
    np.testing.assert_allclose(centre["v_o_scaled"], 1.0, rtol=1e-12)  # v_o / v_o(0) at x_bar = 0
    one = outlet[outlet["value"] == 0.8]
    np.testing.assert_allclose(one["v_o"], ds["v_o"].sel({KEY: 0.8}).values, rtol=1e-9)
    cl = silodem.read_csv(copy / "figures" / f"sweep_centreline_{KEY}.csv")
    assert set(cl["value"]) == {0.1, 0.4, 0.8} and cl["y"].max() <= figures.CENTRELINE_TOP
    # The report shows each, with its caption naming the key.
    from silodem import report

    page = report.build_html(figures.load_quietly(copy), copy / "figures")
    for n in names:
        assert f'id="{n}"' in page
    assert "against contact.mu_p" in page


def test_a_study_without_sweeps_draws_no_sweep_figure(tiny_study):
    from silodem import figures

    st = figures.load_quietly(tiny_study)
    assert [d.name for d in figures.figures_of(st) if d.family.startswith("sweep_")] == []


def test_the_stagnant_angle_of_each_value_and_its_figure(sweep_study, tmp_path):
    from silodem import figures
    from silodem.stagnant import stagnant_angles

    ds = silodem.load_sweep(sweep_study, KEY)
    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles", "member-*.tmp"))
    r = figures.render(copy, only=["sweep_stagnant"])
    assert [Path(p).name for p in r["png"]] == [f"sweep_stagnant_{KEY}.png"]
    drawn = silodem.read_csv(copy / "figures" / f"sweep_stagnant_{KEY}.csv")
    for value, case in CASES.items():
        a = stagnant_angles(data.load_run(sweep_study / case / "merged"))
        one = ds.sel({KEY: value})
        np.testing.assert_array_equal([float(one[n]) for n in ("stagnant_angle", "stagnant_angle_se",
                                                               "stagnant_angle_left", "stagnant_angle_right",
                                                               "stagnant_foot", "stagnant_foot_se")],
                                      [a.angle, a.angle_se, a.left.angle, a.right.angle, a.foot, a.foot_se])
        np.testing.assert_array_equal(one["member_stagnant_angle"].values, a.member_angles)
        np.testing.assert_array_equal(one["member_stagnant_foot"].values, a.member_feet)
        rows = drawn[drawn["value"] == value]
        assert len(rows) == max(1, a.left.x.size + a.right.x.size)
        np.testing.assert_allclose(rows["angle"].unique(), [a.angle], rtol=1e-9)  # the CSV's 10 digits
        np.testing.assert_allclose(rows["foot"].unique(), [a.foot], rtol=1e-9)
        right = rows[rows["side"] == 1]
        np.testing.assert_allclose(right["x_b"], a.right.x, rtol=1e-9)
        np.testing.assert_allclose(right["side_foot"].unique(), [a.right.foot], rtol=1e-9)
    assert ds["stagnant_angle"].attrs["units"] == "deg" and ds["stagnant_foot"].attrs["units"] == "d"
    assert np.isfinite(ds["stagnant_angle"].values).any()  # the tiny silo's corners hold a zone


def test_values_with_different_member_counts_load_side_by_side(sweep_study, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles"))
    shutil.rmtree(copy / CASES[0.8] / "member-001")  # as a study resumed with more members leaves its values
    ds = silodem.load_sweep(copy, KEY)
    assert ds["members"].values.tolist() == [2, 2, 1]
    np.testing.assert_array_equal(ds["member_discharge_rate"].sel({KEY: 0.8}).values[1:], [np.nan])
    assert np.isfinite(ds["member_discharge_rate"].sel({KEY: 0.1}).values).all()


def test_the_mean_avalanche_size_of_each_value_and_its_figure(sweep_study, tmp_path):
    from silodem import figures

    copy = tmp_path / "copy"
    shutil.copytree(sweep_study, copy, ignore=shutil.ignore_patterns("piles", "member-*.tmp"))
    r = figures.render(copy, only=["sweep_avalanche"])  # no [clog]: no avalanche, no figure
    assert r["png"] == [] and r["skipped"] == [f"sweep_avalanche_{KEY}"]
    assert np.isnan(silodem.load_sweep(copy, KEY)["avalanches"].values).all()
    for k, clogs in enumerate((3, 4)):  # a merge has no "clogs": the loader sums its members'
        p = copy / CASES[0.1] / f"member-{k:03d}" / "summary.json"
        p.write_text(json.dumps(dict(json.loads(p.read_text()), clogs=clogs)))
    assert silodem.load_sweep(copy, KEY)["clogs"].sel({KEY: 0.1}).item() == 7.0
    # A clogging study's merged summary.json keys (docs/ANALYSIS.md "Clogging"), written into each value's merge.
    sizes = {0.1: (12, 40.0, 9.0, 55.0, 14.0), 0.4: (20, 25.0, 5.0, 31.0, 6.0), 0.8: (31, 11.0, 2.0, 13.0, 2.5)}
    for value, case in CASES.items():
        p = copy / case / "merged" / "summary.json"
        s = json.loads(p.read_text())
        n, mean, se, cens, cens_se = sizes[value]
        s.update(avalanches=n, clogs=n + 2, mean_avalanche_size=mean, mean_avalanche_size_se=se,
                 mean_avalanche_size_censored=cens, mean_avalanche_size_censored_se=cens_se)
        p.write_text(json.dumps(s))
    r = figures.render(copy, only=["sweep_avalanche"])
    assert [Path(p).name for p in r["png"]] == [f"sweep_avalanche_{KEY}.png"]
    drawn = silodem.read_csv(copy / "figures" / f"sweep_avalanche_{KEY}.csv")
    assert drawn["value"].tolist() == [0.1, 0.4, 0.8]
    expect = np.array([sizes[v] for v in (0.1, 0.4, 0.8)], dtype=float)
    np.testing.assert_array_equal(drawn[["avalanches", "mean_avalanche_size", "mean_avalanche_size_se",
                                         "mean_avalanche_size_censored", "mean_avalanche_size_censored_se"]].values,
                                  expect)
    np.testing.assert_array_equal(drawn["clogs"], expect[:, 0] + 2)
    np.testing.assert_array_equal(drawn["members"], [2, 2, 2])
