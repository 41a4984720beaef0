# Owns: tests of the <s>(D) laws (silodem.avalanche_laws) on synthetic data drawn from a known law, and of their
# place in fits.json and the clogging figures. Not here: the pooling of avalanches (C++: CensoredAvalanches).
"""Each law fitted to points drawn from it: the data prefer it (lowest AIC), its parameters come back within their
standard errors; the other laws are told apart."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from silodem import avalanche_laws, figures
from silodem.avalanche_laws import LAWS, compare_laws

pytest.importorskip("scipy")

D = np.linspace(2.0, 6.0, 9)  # [d] nine orifice widths
TRUTH = {"exp_D": {"ln_A": math.log(2.0), "a": 1.1}, "exp_D2": {"ln_A": math.log(3.0), "b": 0.12},
         "power": {"ln_A": math.log(50.0), "D_c": 6.5, "gamma": 2.0}}
# The same laws written out here, not through the module's own functions.
LAW_OF = {"exp_D": lambda D: 2.0 * np.exp(1.1 * D), "exp_D2": lambda D: 3.0 * np.exp(0.12 * D**2),
          "power": lambda D: 50.0 * (6.5 - D) ** -2.0}
REL = 0.05  # [1] relative standard error of each point (lognormal scatter of that size)
SEEDS = 20


def points(law: str, seed: int | None):
    s = LAW_OF[law](D)
    if seed is not None:
        s = s * np.exp(np.random.default_rng(seed).normal(0.0, REL, D.size))
    return s, REL * s


@pytest.mark.parametrize("law", list(LAWS))
def test_exact_points_of_a_law_give_it_back(law):
    s, se = points(law, None)
    r = compare_laws(D, s, se)
    assert r["preferred"] == law, r["delta_aic"]
    fit = r["models"][law]
    assert fit["chi2"] < 1e-8
    for name, value in TRUTH[law].items():
        assert fit["params"][name] == pytest.approx(value, rel=1e-5, abs=1e-7), name


@pytest.mark.parametrize("law", list(LAWS))
def test_noisy_points_prefer_their_law_and_recover_its_parameters(law):
    """Over SEEDS draws: the true law has the lowest AIC in at least 70 % of them (a law with one parameter more
    that nests it, as the power law nests an exponential in D as D_c -> infinity, wins by chance when its chi^2
    drops by more than 2: P(chi^2_1 > 2) = 16 %), the two exponentials never confuse each other (dAIC > 10), and
    every fitted parameter is within 3.5 of its standard errors of the truth."""
    preferred = 0
    for seed in range(SEEDS):
        s, se = points(law, seed)
        r = compare_laws(D, s, se)
        preferred += r["preferred"] == law
        if law != "power":
            other = "exp_D2" if law == "exp_D" else "exp_D"
            assert r["delta_aic"][other] - r["delta_aic"][law] > 10, (seed, r["delta_aic"])
        fit = r["models"][law]
        assert fit["weighted"] and fit["dof"] == D.size - len(LAWS[law]["params"])
        for name, value in TRUTH[law].items():
            assert abs(fit["params"][name] - value) < 3.5 * fit["errors"][name], (seed, name, fit["params"])
    assert preferred >= 0.7 * SEEDS, f"{law} preferred in {preferred} of {SEEDS}"


def test_a_law_without_degrees_of_freedom_or_errors_is_not_ranked():
    s, se = points("exp_D2", None)
    r = compare_laws(D[:3], s[:3], se[:3])  # the power law passes through any three points
    assert r["models"]["power"]["dof"] == 0 and "power" not in r["delta_aic"]
    assert r["preferred"] == "exp_D2" and "not ranked" in r["message"]
    r = compare_laws(D, s, np.full(D.size, np.nan))  # one member per D: no standard errors
    assert r["preferred"] is None and "standard errors" in r["message"]
    assert all(not m["weighted"] for m in r["models"].values())


def test_fits_json_and_the_figures_of_a_clogging_study(tiny_study, tmp_path):
    """A copy of the tiny study whose D sweep pooled avalanches (summary keys written by hand, one case without a
    clog): fits.json gets avalanche_laws from the censored means, fig_avalanche_law draws them with the fitted
    curves of fits.json, fig_avalanche_collapse scales each D's sizes by their mean."""
    import shutil

    s = tmp_path / "s"
    shutil.copytree(tiny_study, s, ignore=shutil.ignore_patterns("figures"))
    cases = figures.load_quietly(s).d_sweep()
    sizes = [[2, 4, 9], [10, 30, 50, 70]]
    censored = [(6.0, 1.5), (None, None)]  # the second: no counted clog (only a lower bound)
    for c, sz, (mean, se) in zip(cases, sizes, censored):
        m = c.path / "merged"
        (m / "avalanches.csv").write_text("member,size\n" + "".join(f"0,{v}\n" for v in sz))
        summary = json.loads((m / "summary.json").read_text())
        summary.update({"avalanches": len(sz), "mean_avalanche_size": float(np.mean(sz)),
                        "mean_avalanche_size_se": 1.0, "mean_avalanche_size_censored": mean,
                        "mean_avalanche_size_censored_se": se, "avalanche_exits": 42.0})
        (m / "summary.json").write_text(json.dumps(summary))
    st = figures.load_quietly(s)
    laws = avalanche_laws.study_avalanche_laws(st)
    assert laws["estimator"] == "mean_avalanche_size_censored"
    assert laws["points"]["D"] == [c.D for c in cases] and laws["points"]["s"][0] == 6.0
    assert laws["left_out"] == [cases[1].name] and laws["preferred"] is None
    fits = {"avalanche_laws": {"models": {"exp_D": {"params": {"ln_A": 0.5, "a": 0.25}}}}}
    law = figures.fig_avalanche_law(st, fits)
    assert law.columns == ["D", "s", "s_se", "avalanches", "exp_D", "exp_D2", "power"]
    assert law.rows[0][4] == pytest.approx(math.exp(0.5 + 0.25 * cases[0].D))
    assert math.isnan(law.rows[0][5]) and math.isnan(law.rows[1][1])
    col = figures.fig_avalanche_collapse(st, {})
    first = [r for r in col.rows if r[0] == cases[0].D]
    assert [(r[1], r[2]) for r in first] == [pytest.approx((2 / 5, 1.0)), pytest.approx((4 / 5, 2 / 3)),
                                             pytest.approx((9 / 5, 1 / 3))]
    assert all(r[3] == 5.0 for r in first)
