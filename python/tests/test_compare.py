"""silodem.compare: bin-by-bin tests of two ensembles' centreline tables, against numbers worked out by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from silodem import compare


def table(y, v, v_se, phi=None):
    d = {"y": y, "v": v, "v_se": v_se}
    if phi is not None:
        d["phi"] = phi
    return pd.DataFrame(d)


def test_a_shift_beyond_the_errors_is_counted_in_every_bin_and_measured_exactly():
    y = np.arange(10.0)
    a = table(y, np.full(10, 2.0), np.full(10, 0.01))
    b = table(y, np.full(10, 2.2), np.full(10, 0.01))
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.5)
    assert r.bins == 10 and r.beyond == 10
    assert r.rel_diff == pytest.approx(0.1)
    # 4 members a side, equal errors: Welch's dof = 6 in every bin
    assert r.expected == pytest.approx(10 * 2 * stats.t.sf(2.5, 6))


def test_a_difference_inside_the_errors_is_not_counted_and_bins_are_matched_on_y():
    a = table([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [0.1, 0.1, 0.1])
    # b in another order and with a bin a lacks; bin y = 0 differs by 2.4 combined s.e. (0.1 * sqrt(2) * 2.4)
    b = table([2.0, 0.0, 1.0, 5.0], [3.0, 1.0 + 0.24 * np.sqrt(2.0), 2.0, 9.0], [0.1, 0.1, 0.1, 0.1])
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.5)
    assert r.bins == 3 and r.beyond == 0
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.3)
    assert r.beyond == 1


def test_unequal_errors_and_members_get_welchs_degrees_of_freedom():
    a = table([0.0], [1.0], [0.1])
    b = table([0.0], [1.0], [0.2])
    (r,) = compare.compare_columns(a, b, 4, 8, columns=("v",), z=2.5)
    dof = (0.1**2 + 0.2**2) ** 2 / (0.1**4 / 3 + 0.2**4 / 7)  # 9.55
    assert r.expected == pytest.approx(2 * stats.t.sf(2.5, dof))
    assert r.expected != pytest.approx(2 * stats.t.sf(2.5, 10), rel=1e-3)


def test_the_mean_difference_weights_bins_by_their_sampling_variance():
    # bin 0: +10 % with s.e. 1 % a side; bin 1: -50 % with s.e. 50 %: the precise bin dominates
    a = table([0.0, 1.0], [1.0, 1.0], [0.01, 0.5])
    b = table([0.0, 1.0], [1.1, 0.5], [0.01, 0.5])
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.5)
    var = np.array([(0.01**2 + 1.1**2 * 0.01**2), (0.5**2 + 0.5**2 * 0.5**2)])
    w = 1 / var
    assert r.rel_diff == pytest.approx((w[0] * 0.1 + w[1] * -0.5) / w.sum())
    assert r.rel_diff_se == pytest.approx(1 / np.sqrt(w.sum()))
    assert 0.09 < r.rel_diff < 0.1


def test_bins_without_an_error_or_a_value_are_left_out():
    a = table([0.0, 1.0, 2.0], [1.0, np.nan, 1.0], [0.1, 0.1, 0.0])
    b = table([0.0, 1.0, 2.0], [1.0, 1.0, 5.0], [0.1, 0.1, 0.1])
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",))
    assert r.bins == 1 and r.beyond == 0


def test_samples_of_one_flow_exceed_about_as_often_as_expected():
    rng = np.random.default_rng(3)
    n, members = 4000, 4
    y = np.arange(n, dtype=float)
    # each side: the mean and standard error of `members` draws per bin, true value 1, spread 0.05
    da, db = (rng.normal(1.0, 0.05, (n, members)) for _ in range(2))
    a = table(y, da.mean(1), da.std(1, ddof=1) / np.sqrt(members))
    b = table(y, db.mean(1), db.std(1, ddof=1) / np.sqrt(members))
    (r,) = compare.compare_columns(a, b, members, members, columns=("v",))
    assert r.beyond == pytest.approx(r.expected, rel=0.25)
    assert abs(r.rel_diff) < 4 * r.rel_diff_se


def test_a_column_without_errors_gets_only_its_mean_difference():
    a = table([0.0, 1.0], [1.0, 1.0], [0.1, 0.1], phi=[0.80, 0.80])
    b = table([0.0, 1.0], [1.0, 1.0], [0.1, 0.1], phi=[0.84, 0.88])
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("phi",))
    assert np.isnan(r.expected) and r.rel_diff == pytest.approx(0.075)


def test_rates_are_compared_by_their_standard_errors():
    def rate(r, se):
        return {"discharge_rate": r, "discharge_rate_se": se, "members": 4}
    r = compare.compare_rates(rate(100.0, 1.0), rate(104.0, 1.0))
    assert r.beyond == 1 and r.rel_diff == pytest.approx(0.04)
    assert compare.compare_rates(rate(100.0, 2.0), rate(104.0, 2.0)).beyond == 0
    r = compare.compare_rates(rate(100.0, float("nan")), rate(104.0, 1.0))  # one member: no error to test
    assert r.bins == 0 and r.beyond == 0 and r.rel_diff == pytest.approx(0.04)


def test_bad_summaries_and_tables_name_their_file(tmp_path):
    d = tmp_path / "merged"
    (d / "tables").mkdir(parents=True)
    (d / "tables" / "centreline.csv").write_text("y,v,v_se\n0,1,0.1\n")
    (d / "summary.json").write_text('{"discharge_rate": 1.0, "discharge_rate_se": null}')
    assert np.isnan(compare.read_summary(d)["discharge_rate_se"]) and compare.read_summary(d)["members"] == 1
    for text, reason in (("{", "not valid JSON"), ('{"members": 4}', "no key"), ('{"discharge_rate": "x"}', "not a number")):
        (d / "summary.json").write_text(text)
        with pytest.raises(compare.CorruptFileError, match=reason) as e:
            compare.read_summary(d)
        assert str(d / "summary.json") in str(e.value)
    (d / "tables" / "centreline.csv").write_text("")
    with pytest.raises(compare.CorruptFileError, match="empty") as e:
        compare.read_centreline(d)
    assert "centreline.csv" in str(e.value)


def test_an_ensemble_against_itself_and_against_another_case(tiny_study):
    cases = sorted(p for p in tiny_study.iterdir() if (p / "merged").is_dir())
    same = compare.compare(cases[0], cases[0] / "merged")
    assert all(r.beyond == 0 and r.rel_diff == 0 for r in same)
    assert [r.quantity for r in same] == ["discharge_rate", "v", "I", "phi"]
    other = compare.compare(cases[0], cases[-1])
    assert any(r.rel_diff != 0 for r in other)


def test_the_command_names_a_folder_that_is_not_an_ensemble(tmp_path, capsys):
    assert compare.main([str(tmp_path), str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err and "not an ensemble folder" in err
