"""load_run / load_study on a real tiny run and study: the values equal the CSVs and fields.h5 (read with
h5py directly), the layout is the one the C++ writes."""

from __future__ import annotations

import csv
import json
import math
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import xarray as xr

import silodem
from conftest import TINY_CASES


def parse_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """The CSV by the standard library alone: header, float matrix (nan for 'nan')."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, np.array([[float(c) for c in r] for r in body], dtype=float).reshape(len(body), len(header))


def assert_frame_equals_csv(df: pd.DataFrame, path: Path) -> None:
    header, values = parse_csv(path)
    assert list(df.columns) == header, path
    np.testing.assert_array_equal(df.to_numpy(dtype=float), values, err_msg=str(path))


def check_run_against_files(run: silodem.Run, d: Path) -> None:
    with h5py.File(d / "fields.h5", "r") as f:
        assert run.fields.sizes == {"y": f["y"].shape[0], "x": f["x"].shape[0]}
        np.testing.assert_array_equal(run.fields["x"].values, f["x"][()])
        np.testing.assert_array_equal(run.fields["y"].values, f["y"][()])
        assert run.fields["x"].attrs["units"] == "d" and run.fields["y"].attrs["units"] == "d"
        assert set(run.fields.data_vars) == set(f["fields"]) | {f"{n}_se" for n in f["fields"]}
        trusted = f["fields/trusted"][()] > 0
        assert trusted.any() and (~trusted).any()
        for name, ds in f["fields"].items():
            da = run.fields[name]
            assert da.dims == ("y", "x")
            units = ds.attrs["units"]
            assert da.attrs["units"] == (units.decode() if isinstance(units, bytes) else units)
            np.testing.assert_array_equal(da.values, ds[()], err_msg=name)  # NaN == NaN here
            if name not in ("n_samples", "trusted"):
                assert np.isnan(da.values[~trusted]).all(), f"{name} is not NaN where untrusted"
            se = run.fields[f"{name}_se"]
            assert se.dims == ("y", "x") and se.attrs["units"] == da.attrs["units"], name
            if "fields_se" in f:
                want = f["fields_se"][name][()]
                if name not in ("n_samples", "trusted"):
                    want = np.where(trusted, want, np.nan)
                np.testing.assert_array_equal(se.values, want, err_msg=f"{name}_se")
            else:
                assert np.isnan(se.values).all(), f"{name}_se of a single run"
        for name, ds in f["accumulators"].items():
            np.testing.assert_array_equal(run.accumulators[name].values, ds[()], err_msg=name)
        for k, v in f.attrs.items():
            got = run.fields.attrs[k]
            assert got == (v.decode() if isinstance(v, bytes) else v), k
        assert ("fields_se" in f) == ("members" in f), "a merge has /fields_se, a single run none"
        if "members" in f:
            assert run.members is not None
            for name, ds in f["members"].items():
                np.testing.assert_array_equal(run.members[name].values, ds[()], err_msg=name)
        else:
            assert run.members is None
    assert run.summary == json.loads((d / "summary.json").read_text())
    csvs = sorted(d.glob("*.csv")) + sorted((d / "tables").glob("*.csv"))
    assert sorted(run.tables) == sorted(p.stem for p in csvs)
    for p in csvs:
        assert_frame_equals_csv(run.tables[p.stem], p)


def test_load_run_equals_files(tiny_run):
    run = silodem.load_run(tiny_run)
    check_run_against_files(run, tiny_run)
    assert run.config == tomllib.loads((tiny_run / "config.toml").read_text())
    assert run.config["particles"]["count"] == 400
    assert run.fields.attrs["format"] == "silodem-fields-1"
    assert int(run.fields.attrs["members"]) == 1 and not run.is_merged
    assert {"discharge", "outlet_velocity", "centreline", "equi_inertial", "field"} <= set(run.tables)


def test_fields_and_tables_agree_by_coordinate(tiny_run):
    """field.csv (one row per bin, 9 digits) is the same numbers as the Dataset, bin by bin: the axes are
    (y, x) with the coordinates the CSV names."""
    run = silodem.load_run(tiny_run)
    t = run.tables["field"]
    for col in ("n_samples", "phi", "vx", "vy", "v", "P", "gammadot", "I", "mu", "T"):
        got = run.fields[col].sel(x=xr.DataArray(t["x"]), y=xr.DataArray(t["y"])).values
        np.testing.assert_allclose(got, t[col].to_numpy(), rtol=1e-8, atol=0, equal_nan=True, err_msg=col)
    # The outlet row of the outlet table is the y = 0 row of the fields.
    o = run.tables["outlet_velocity"]
    np.testing.assert_allclose(run.fields["v"].sel(y=0.0, x=xr.DataArray(o["x"])).values, o["v_o"], rtol=1e-8,
                               equal_nan=True)


def test_load_study_every_case(tiny_study):
    st = silodem.load_study(tiny_study)
    manifest = json.loads((tiny_study / "study.json").read_text())
    assert st.manifest == manifest
    assert {c.name: (c.D, c.H, c.N) for c in st.cases} == TINY_CASES
    assert st.orifice_sweep_height == 20 and st.height_sweep_orifice == 8
    assert [c.name for c in st.d_sweep()] == ["D6-H20", "D8-H20"]
    assert [c.name for c in st.h_sweep()] == ["D8-H10", "D8-H20"]
    assert st.base().name == "D8-H20"
    for c in st.cases:
        assert c.members == 2
        assert [p.name for p in c.member_dirs] == ["member-000", "member-001"]
        for p, s in zip(c.member_dirs, c.member_summaries):
            assert s == json.loads((p / "summary.json").read_text())
        assert c.merged.is_merged and c.merged.members.sizes["member"] == 2
        check_run_against_files(c.merged, c.path / "merged")
        assert c.merged.config["silo"]["orifice_width"] == c.D
        w = c.member_values("discharge_mass_rate")
        assert np.allclose(np.mean(w), c.merged.summary["discharge_mass_rate"], rtol=1e-12)
        assert c.wall_seconds is not None and c.wall_seconds["computed"] == 2
    table = st.case_table()
    assert list(table["case"]) == [c.name for c in st.cases]
    for _, r in table.iterrows():
        s = st[r["case"]].merged.summary
        assert r["discharge_rate"] == s["discharge_rate"] and r["discharge_mass_rate_se"] == s["discharge_mass_rate_se"]
        assert r["wall_seconds"] > 0
    m0 = st["D6-H20"].member(0)
    check_run_against_files(m0, tiny_study / "D6-H20" / "member-000")
    assert "snapshot" in m0.tables and len(m0.tables["snapshot"]) == 400


def test_load_study_without_manifest(tiny_study, tmp_path):
    """No study.json: the cases come from the folder names, the D sweep at the most common H, the H sweep at
    the largest D (what `silodem figures` has always done)."""
    import shutil

    copy = tmp_path / "s"
    shutil.copytree(tiny_study, copy, ignore=shutil.ignore_patterns("figures"))
    (copy / "study.json").unlink()
    st = silodem.load_study(copy)
    assert {c.name: (c.D, c.H, c.N) for c in st.cases} == TINY_CASES
    assert st.orifice_sweep_height == 20 and st.height_sweep_orifice == 8 and st.manifest is None


def test_unmerged_case_is_skipped_with_a_warning(tiny_study, tmp_path):
    import shutil

    copy = tmp_path / "s"
    shutil.copytree(tiny_study, copy, ignore=shutil.ignore_patterns("figures"))
    shutil.rmtree(copy / "D8-H10" / "merged")
    with pytest.warns(UserWarning, match="D8-H10"):
        st = silodem.load_study(copy)
    assert st.skipped == ["D8-H10"] and len(st.cases) == 2


def test_standard_errors_are_the_members_own_scatter(tiny_study):
    """v_se, P_se, I_se, phi_se of a merge equal sd / sqrt(M) of the members' own fields (/members, M = 2: half
    the members' difference), computed here with numpy, NaN where a member lacks the bin; NAME_se has NAME's units."""
    run = silodem.load_study(tiny_study)["D8-H20"].merged
    m = run.members
    for name in ("v", "P", "gammadot", "I", "phi"):
        a = m[name].values
        both = np.isfinite(a).all(axis=0)
        want = np.where(both, np.abs(a[0] - a[1]) / 2.0, np.nan)
        got = run.fields[f"{name}_se"].values
        np.testing.assert_allclose(got, np.where(np.isfinite(run.fields[name].values), want, np.nan), rtol=1e-12,
                                   atol=1e-15, equal_nan=True, err_msg=name)
        assert run.fields[f"{name}_se"].attrs["units"] == run.fields[name].attrs["units"]
        assert (got[both] > 0).any() and np.isnan(got[~both]).all(), name
    assert run.fields["v_se"].attrs["units"] == "sqrt(g d)"


def test_units_and_nan_semantics(tiny_run):
    f = silodem.load_run(tiny_run).fields
    assert f["v"].attrs["units"] == "sqrt(g d)" and f["P"].attrs["units"] == "rho g d"
    assert f["gammadot"].attrs["units"] == "sqrt(g/d)" and f["I"].attrs["units"] == "1"
    # Untrusted bins (below the closed base: zero accessible area) hold NaN, never 0; n_samples keeps counts.
    below = f.sel(y=-1.0, x=f.x.max())
    assert float(below["trusted"]) == 0 and math.isnan(float(below["v"])) and float(below["n_samples"]) == 0


def test_fields_h5_dimension_scales(tiny_run, tiny_study):
    """/x and /y are HDF5 dimension scales attached to every gridded dataset, so h5py names the axes."""
    for path in (tiny_run / "fields.h5", tiny_study / "D8-H20" / "merged" / "fields.h5"):
        with h5py.File(path, "r") as f:
            assert h5py.h5ds.is_scale(f["x"].id) and h5py.h5ds.is_scale(f["y"].id)
            for group, first in (("fields", 0), ("accumulators", 0), ("members", 1)):
                if group not in f:
                    assert group == "members" and path.parent == tiny_run
                    continue
                for name, ds in f[group].items():
                    if ds.ndim < 2:  # /members/discharge_rate
                        continue
                    assert ds.dims[first].label == "y" and ds.dims[first + 1].label == "x", (group, name)
                    assert ds.dims[first][0] == f["y"] and ds.dims[first + 1][0] == f["x"], (group, name)
            # the loader still reads it (the scales' own attributes are not fields)
        run = silodem.load_run(path.parent)
        assert run.fields["v"].dims == ("y", "x")
