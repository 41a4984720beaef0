"""A chains study through the Python side: load_study's protocol, blocks and block_autocorrelation, the
autocorrelation map (figures.chains), and silodem.compare's --fields test against fields_se."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from conftest import TINY_STUDY, run_silodem
from silodem import compare, load_study
from silodem import figures
from silodem.figures import fig_block_autocorrelation

# conftest's tiny study reduced to its base case D = 8, H = 20 (N = 400), as 2 chains of 2 blocks of 4000 steps.
CHAIN_EDITS = (("runs = 2\nsteps = 8000", 'runs = 4\nsteps = 4000\nprotocol = "chains"\nchains = 2'),
               ("orifice_widths = [6, 8]", "orifice_widths = [8]"),
               ("heights = [10, 20]\nparticle_counts = [200, 400]", "heights = [20]\nparticle_counts = [400]"),
               ("snapshots_per_member = 1", "snapshots_per_member = 0"))


def chain_study_config() -> str:
    text = TINY_STUDY
    for old, new in CHAIN_EDITS:
        assert old in text, f"conftest's TINY_STUDY has no {old!r}"
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def chain_study(tmp_path_factory):
    d = tmp_path_factory.mktemp("chains")
    (d / "study.toml").write_text(chain_study_config())
    run_silodem("study", str(d / "study.toml"), "--out", str(d / "study"), "--no-figures", "--quiet", "--jobs", "2")
    return d / "study"


def test_load_study_knows_the_protocol_and_each_blocks_place(chain_study, tiny_study):
    st = load_study(chain_study)
    assert st.protocol == "chains" and st.chains == 2
    case = st["D8-H20"]
    b = case.blocks()
    assert list(b["member"]) == [f"member-00{k}" for k in range(4)]
    assert list(b["chain"]) == [0, 1, 0, 1] and list(b["block"]) == [0, 0, 1, 1]
    assert np.allclose(b["discharge_rate"], case.member_values("discharge_rate"))
    ac = case.block_autocorrelation
    assert ac["blocks"] == 4 and ac["chains"] == 2 and ac["threshold"] == pytest.approx(1.0)
    t = case.table("block_autocorrelation")
    assert list(t.columns) == ["x", "y", "v", "I"]
    assert int(np.isfinite(t["v"]).sum()) == ac["v"]["bins"] > 0
    assert int((t["v"] > ac["threshold"]).sum()) == ac["v"]["beyond"]
    members = load_study(tiny_study)
    assert members.protocol == "members" and members.chains is None
    assert members.cases[0].blocks() is None and members.cases[0].block_autocorrelation is None


def test_the_map_marks_the_bins_above_the_threshold_and_is_none_for_members(chain_study, tiny_study):
    st = load_study(chain_study)
    f = fig_block_autocorrelation(st, {})
    d = f.data()
    thr = st.base().block_autocorrelation["threshold"]
    ok = np.isfinite(d["v"])
    assert ok.any()
    assert np.array_equal(d["v_beyond"][ok] == 1.0, d["v"][ok] > thr)
    assert np.isnan(d["v_beyond"][~ok]).all()
    assert fig_block_autocorrelation(load_study(tiny_study), {}) is None
    result = figures.render(chain_study, only=["fig_block_autocorrelation"], log=io.StringIO())
    png = chain_study / "figures" / "fig_block_autocorrelation.png"
    assert result["png"] == [str(png)] and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fields_are_matched_on_x_and_y():
    a = pd.DataFrame({"x": [0.0, 1.0], "y": [0.0, 0.0], "v": [1.0, 2.0], "v_se": [0.01, 0.01]})
    b = pd.DataFrame({"x": [1.0, 0.0], "y": [0.0, 0.0], "v": [2.0, 1.0], "v_se": [0.01, 0.01]})
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), on=("x", "y"), label="{q} (field)")
    assert r.quantity == "v (field)" and r.bins == 2 and r.beyond == 0 and r.rel_diff == 0
    (r,) = compare.compare_columns(a, b.assign(x=[0.0, 1.0]), 4, 4, columns=("v",), on=("x", "y"))
    assert r.beyond == 2  # paired the wrong way round: 1 against 2, 100 s.e. apart


def test_compare_tests_every_field_bin_against_fields_se(chain_study, tiny_study):
    case = chain_study / "D8-H20"
    rows = compare.compare(case, case, fields=compare.FIELD_COLUMNS)
    names = [r.quantity for r in rows]
    assert names[-3:] == ["v (field)", "I (field)", "phi (field)"]
    assert all(r.beyond == 0 and r.rel_diff == 0 for r in rows[-3:])
    f = compare.field_table(case / "merged")
    assert {"x", "y", "phi", "phi_se"} <= set(f.columns)
    assert rows[-1].bins == int((np.isfinite(f["phi"]) & np.isfinite(f["phi_se"]) & (f["phi_se"] > 0)
                                 & (f["phi"] != 0)).sum()) > 50
    other = compare.compare(case, tiny_study / "D8-H20", fields=("v",))
    assert other[-1].quantity == "v (field)" and other[-1].rel_diff != 0
