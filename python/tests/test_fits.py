"""The fits recover known parameters from synthetic data, and their standard errors are right: over many
synthetic draws the pulls (estimate - truth) / s.e. have mean 0 and standard deviation 1."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from silodem import fits


def test_beverloo_exact_data():
    D = np.arange(9.0, 15.0)
    W = fits.beverloo(D, 1.3, 1.4)
    r = fits.fit_beverloo(D, W, np.full(D.size, 0.01))
    assert r["C"] == pytest.approx(1.3, rel=1e-6) and r["k"] == pytest.approx(1.4, abs=1e-5)
    assert r.weighted and r.dof == 4 and r.chi2 < 1e-8
    # k < 0 is allowed (short runs can favour it) and g, d enter as written.
    W2 = fits.beverloo(D, 0.9, -0.8, g=2.0, d=1.0)
    r2 = fits.fit_beverloo(D, W2, np.full(D.size, 0.01), g=2.0)
    assert r2["k"] == pytest.approx(-0.8, abs=1e-5) and r2["C"] == pytest.approx(0.9, rel=1e-6)


def pulls(truth: dict, draws: int, make, fit) -> dict:
    rng = np.random.default_rng(12345)
    out = {k: [] for k in truth}
    for _ in range(draws):
        x, y, se = make(rng)
        r = fit(x, y, se)
        assert r.weighted
        for k, v in truth.items():
            out[k].append((r[k] - v) / r.se(k))
    return {k: np.asarray(v) for k, v in out.items()}


def check_pulls(p: dict, draws: int) -> None:
    for k, v in p.items():
        assert np.all(np.isfinite(v)), k
        # Mean 0 within ~4 standard errors of the mean, sd 1 within ~4 standard errors of an sd.
        assert abs(v.mean()) < 4 / math.sqrt(draws), (k, v.mean())
        assert abs(v.std(ddof=1) - 1) < 4 / math.sqrt(2 * draws), (k, v.std(ddof=1))
        inside = np.mean(np.abs(v) < 1)
        assert 0.60 < inside < 0.76, (k, inside)  # 68 % of normal pulls lie within 1 s.e.


def test_beverloo_pulls():
    D = np.arange(9.0, 15.0)
    C, k = 1.2, 1.5
    se = 0.01 * fits.beverloo(D, C, k) + 0.05  # a percent of W, like 50 members

    def make(rng):
        return D, fits.beverloo(D, C, k) + rng.normal(0, se), se

    draws = 400
    check_pulls(pulls({"C": C, "k": k}, draws, make, fits.fit_beverloo), draws)


def test_outlet_profile_pulls():
    x = np.linspace(-1, 1, 15)[1:-1]  # D = 14: the 13 inner bins of the central domain
    vmax, nu = 3.2, 0.45
    se = np.full(x.size, 0.04)

    def make(rng):
        return x, fits.outlet_profile(x, vmax, nu) + rng.normal(0, se), se

    draws = 400
    check_pulls(pulls({"v_max": vmax, "nu": nu}, draws, make, fits.fit_outlet_profile), draws)


def test_outlet_profile_ignores_the_edges():
    x = np.linspace(-1, 1, 9)
    v = fits.outlet_profile(x, 2.0, 0.6)
    v[0] = v[-1] = 0.5  # grains still move at |x_bar| = 1, where the model is 0
    r = fits.fit_outlet_profile(x, v, np.full(x.size, 0.01))
    assert r["v_max"] == pytest.approx(2.0, rel=1e-6) and r["nu"] == pytest.approx(0.6, rel=1e-5)
    assert r.n == 7


def test_one_member_gives_nan_errors_and_says_so():
    D = np.arange(9.0, 15.0)
    W = fits.beverloo(D, 1.3, 1.4)
    r = fits.fit_beverloo(D, W, np.full(D.size, np.nan))
    assert r["C"] == pytest.approx(1.3, rel=1e-6) and r["k"] == pytest.approx(1.4, abs=1e-5)
    assert math.isnan(r.se("C")) and math.isnan(r.se("k")) and not r.weighted
    assert "one member" in r.message
    j = r.to_json()
    assert j["errors"] == {"C": None, "k": None}
    json.dumps(j, allow_nan=False)
    p = fits.fit_outlet_profile(np.linspace(-0.8, 0.8, 5), np.ones(5), None)
    assert math.isnan(p.se("nu")) and "one member" in p.message


def test_too_few_points():
    r = fits.fit_beverloo([10.0], [5.0], [0.1])
    assert math.isnan(r["C"]) and math.isnan(r["k"]) and "needs two" in r.message
    p = fits.fit_outlet_profile([0.0, 0.5], [1.0, 0.8], [0.1, 0.1])
    assert math.isnan(p["nu"]) and "needs three" in p.message


def test_study_fits(tiny_study):
    import silodem

    st = silodem.load_study(tiny_study)
    f = fits.study_fits(st)
    json.dumps(f, allow_nan=False)
    b = f["beverloo"]
    assert b["points"]["D"] == [6.0, 8.0] and b["points"]["members"] == [2, 2]
    for c, pt in zip(st.d_sweep(), b["points"]["W"]):
        assert pt == pytest.approx(np.mean(c.member_values("discharge_mass_rate")), rel=1e-12)
    assert b["weighted"] and b["params"]["C"] > 0 and b["errors"]["C"] is not None
    assert set(f["outlet_profile"]["cases"]) == {"D6-H20", "D8-H20"}
    for name, p in f["outlet_profile"]["cases"].items():
        assert p["params"]["v_max"] > 0 and 0 < p["params"]["nu"] < 20, name
