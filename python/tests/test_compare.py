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
    a = table([0.0, 1.0, 2.0], [1.0, 1.0, 1.0], [0.1, 0.1, 0.1])
    # b in another order and with a bin a lacks; the difference is 2.4 combined s.e. (0.1 * sqrt(2) * 2.4)
    b = table([2.0, 0.0, 1.0, 5.0], [1.0, 1.0 + 0.24 * np.sqrt(2.0), 1.0, 9.0], [0.1, 0.1, 0.1, 0.1])
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.5)
    assert r.bins == 3 and r.beyond == 0
    (r,) = compare.compare_columns(a, b, 4, 4, columns=("v",), z=2.3)
    assert r.beyond == 1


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
    r = compare.compare_rates({"discharge_rate": 100.0, "discharge_rate_se": 1.0, "members": 4},
                              {"discharge_rate": 104.0, "discharge_rate_se": 1.0, "members": 4})
    assert r.beyond == 1 and r.rel_diff == pytest.approx(0.04)
    r = compare.compare_rates({"discharge_rate": 100.0, "discharge_rate_se": 2.0, "members": 4},
                              {"discharge_rate": 104.0, "discharge_rate_se": 2.0, "members": 4})
    assert r.beyond == 0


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
