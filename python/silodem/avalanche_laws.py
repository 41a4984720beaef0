# Owns: the laws of the mean avalanche size <s>(D) of a clogging study, their fits and which the data prefer.
# Not here: the curve_fit wrapper and FitResult (fits.py), the figures (figures/clogging.py).
"""Three laws of the mean avalanche size <s> against the orifice width D, fitted with their standard errors:

- ``exp_D``:  <s> = A exp(a D)               (an exponential in D)
- ``exp_D2``: <s> = A exp(b D^2)             (Janda et al., EPL 84, 44002 (2008); Thomas & Durian, PRL 114,
                                              178001 (2015): ln <s> ~ D^2 in 2-D, no critical outlet)
- ``power``:  <s> = A (D_c - D)^(-gamma)     (Zuriguel et al., PRE 71, 051303 (2005), 3-D: a critical D_c)

Each is fitted to ln <s> with sigma = se / <s> (scipy.optimize.curve_fit, absolute sigma): <s> spans decades and
its error is relative (the censored estimator's se grows with it), so the log is where the errors are nearly
symmetric and every point weighs by its own relative error. The weighted chi^2 = sum ((ln <s> - ln model) /
sigma)^2 and the Akaike information criterion AIC = chi^2 + 2 k (k parameters) say which law the data prefer:
the lowest AIC, with the Akaike weights exp(-dAIC / 2) normalised. A law with no degree of freedom left (n <= k
points) passes through every point whatever the data, so it is fitted but not ranked. Without standard errors (one
member per D) nothing is ranked.
"""

from __future__ import annotations

import math

import numpy as np

from .fits import NAN, FitResult, _curve_fit, _json_safe, _nan_result

PROFILE_POINTS = 400  # [1] D_c values tried when starting the power law (a log-spaced profile beyond max D)
PROFILE_SPAN = 1e2    # [1] the profile's D_c - max D reaches this many times the D range (the exponential limit)


# Each law as ln <s>, with ln A for A: a power law near its exponential limit (D_c far beyond the data) has an A
# beyond any float, its logarithm stays modest.
def ln_exp_d(D, ln_A, a):
    return ln_A + a * np.asarray(D, dtype=float)


def ln_exp_d2(D, ln_A, b):
    return ln_A + b * np.asarray(D, dtype=float) ** 2


def ln_power(D, ln_A, D_c, gamma):
    """ln A - gamma ln(D_c - D); NaN at or beyond D_c."""
    gap = D_c - np.asarray(D, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(gap > 0, ln_A - gamma * np.log(np.abs(gap)), np.nan)


LAWS = {
    "exp_D": {"model": "<s> = A exp(a D)", "params": ("ln_A", "a"), "ln_f": ln_exp_d},
    "exp_D2": {"model": "<s> = A exp(b D^2)", "params": ("ln_A", "b"), "ln_f": ln_exp_d2},
    "power": {"model": "<s> = A (D_c - D)^-gamma", "params": ("ln_A", "D_c", "gamma"), "ln_f": ln_power},
}


def law_value(law: str, D, params: dict):
    """<s> of `law` at D for its fitted params (a fits.json entry's "params")."""
    spec = LAWS[law]
    return np.exp(spec["ln_f"](D, *(params[p] for p in spec["params"])))


def _linear_start(x, y, w):
    """Weighted least squares of y = c0 + c1 x (weights w = 1/sigma^2): (c0, c1, chi^2)."""
    X = np.column_stack([np.ones_like(x), x])
    sw = np.sqrt(w)
    c, *_ = np.linalg.lstsq(X * sw[:, None], y * sw, rcond=None)
    r = (y - X @ c) * sw
    return float(c[0]), float(c[1]), float(r @ r)


def _span(D) -> float:
    return float(np.ptp(D)) or 1.0


def _start(law: str, D, ln_s, w):
    """A starting point from the linear problem each law is in log space (the power law: profiled over D_c)."""
    if law == "exp_D":
        c0, c1, _ = _linear_start(D, ln_s, w)
        return (c0, c1)
    if law == "exp_D2":
        c0, c1, _ = _linear_start(D**2, ln_s, w)
        return (c0, c1)
    span = _span(D)
    best = None
    for gap in np.geomspace(1e-3 * span, PROFILE_SPAN * span * (1 - 1e-9), PROFILE_POINTS):
        D_c = float(D.max()) + gap
        c0, c1, chi2 = _linear_start(np.log(D_c - D), ln_s, w)
        if best is None or chi2 < best[0]:
            best = (chi2, c0, D_c, max(-c1, 0.0))
    return best[1:]


def fit_law(law: str, D, s, s_se) -> FitResult:
    """Fits one law of LAWS to ln s with sigma = s_se / s (NaN s.e.: unweighted, errors NaN)."""
    spec = LAWS[law]
    names = spec["params"]
    if len(D) < len(names):
        return _nan_result(names, len(D), f"{law}: {len(D)} orifice width(s) with a mean avalanche size, "
                                          f"{len(names)} parameters")
    ln_s = np.log(s)
    sigma = s_se / s if s_se is not None else None
    w = 1.0 / sigma**2 if sigma is not None and np.all(np.isfinite(sigma)) and np.all(sigma > 0) else np.ones_like(D)
    p0 = _start(law, D, ln_s, w)
    if law == "power":
        # D_c beyond the data and at most PROFILE_SPAN ranges away: further out the law is an exponential in D
        # (gamma / D_c fixed), and D_c's chi^2 valley would be walked for ever.
        top = float(D.max())
        bounds = ([-np.inf, top + 1e-9 * (1.0 + abs(top)), 0.0], [np.inf, top + PROFILE_SPAN * _span(D), np.inf])
    else:
        bounds = ([-np.inf, -np.inf], [np.inf, np.inf])
    r = _curve_fit(spec["ln_f"], D, ln_s, sigma, p0, bounds, names, f"{law} ({spec['model']}) on ln <s>")
    if law == "power" and r.params["D_c"] >= bounds[1][1] * (1 - 1e-6):
        r.message += (f"; D_c at its upper bound ({bounds[1][1]:g}, {PROFILE_SPAN:g} D ranges out): no finite "
                      "critical width, the law is the exponential in D there")
    return r


def compare_laws(D, s, s_se) -> dict:
    """Every law of LAWS fitted to the points (D, s +- s_se) with s > 0; JSON-ready: {"models": {law: {model,
    params, errors, chi2, dof, aic, ...}}, "preferred": law or None, "akaike_weights", "message"}."""
    D, s = np.asarray(D, dtype=float), np.asarray(s, dtype=float)
    se = np.full_like(s, np.nan) if s_se is None else np.asarray(s_se, dtype=float)
    keep = np.isfinite(D) & np.isfinite(s) & (s > 0)
    D, s, se = D[keep], s[keep], se[keep]
    models, aic = {}, {}
    for law, spec in LAWS.items():
        r = fit_law(law, D, s, se)
        k = len(spec["params"])
        a = r.chi2 + 2 * k if r.weighted and math.isfinite(r.chi2) else NAN
        models[law] = {"model": spec["model"], **r.to_json(), "aic": _json_safe(a)}
        if math.isfinite(a) and r.dof > 0:
            aic[law] = a
    out = {"models": models, "preferred": None, "akaike_weights": {}, "delta_aic": {}}
    if not aic:
        out["message"] = ("no law ranked: " + ("the points have no standard errors (one member per D?)"
                                               if not any(m["weighted"] for m in models.values())
                                               else "no law has a degree of freedom left"))
        return out
    best = min(aic, key=aic.get)
    rel = {law: math.exp(-(a - aic[best]) / 2) for law, a in aic.items()}
    total = sum(rel.values())
    out["preferred"] = best
    out["delta_aic"] = {law: a - aic[best] for law, a in aic.items()}
    out["akaike_weights"] = {law: v / total for law, v in rel.items()}
    unranked = [law for law in LAWS if law not in aic]
    out["message"] = (f"{best} has the lowest AIC = chi^2 + 2k over {len(D)} points" +
                      (f"; not ranked (no degree of freedom or no fit): {', '.join(unranked)}" if unranked else ""))
    return _json_safe(out)


# ---------------------------------------------------------------- a study's points and fits

CENSORED = "mean_avalanche_size_censored"
COMPLETE = "mean_avalanche_size"


def _num(summary: dict, key: str) -> float:
    v = summary.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else NAN


def avalanche_points(study) -> dict:
    """<s> +- s.e. of every D-sweep case whose merge pooled avalanches (merged/summary.json): the censored mean
    (every exit after a member's first clog over the clogs, avalanche_merge.hpp) when every case has it, else
    the mean of the complete avalanches (merges written before the censored mean). {"estimator", "D", "s",
    "s_se", "avalanches", "cases"}: a case without a counted clog has s NaN (only a lower bound on <s>)."""
    cases = [c for c in study.d_sweep() if "avalanches" in c.merged.summary]
    key = CENSORED if cases and all(CENSORED in c.merged.summary for c in cases) else COMPLETE
    return {"estimator": key, "D": np.asarray([c.D for c in cases], dtype=float),
            "s": np.asarray([_num(c.merged.summary, key) for c in cases], dtype=float),
            "s_se": np.asarray([_num(c.merged.summary, f"{key}_se") for c in cases], dtype=float),
            "avalanches": np.asarray([_num(c.merged.summary, "avalanches") for c in cases], dtype=float),
            "cases": [c.name for c in cases]}


def study_avalanche_laws(study) -> dict | None:
    """fits.json's "avalanche_laws" for a clogging study (None for a study without avalanches): the points, the
    cases left out (no clog: <s> unknown, only bounded below), and compare_laws's fits and preference."""
    pts = avalanche_points(study)
    if not pts["cases"]:
        return None
    ok = np.isfinite(pts["s"]) & (pts["s"] > 0)
    return _json_safe({
        "estimator": pts["estimator"], "H": study.orifice_sweep_height,
        "fitted_on": "ln <s> with sigma = s.e. / <s> (absolute), scipy.optimize.curve_fit",
        "points": {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in pts.items() if k != "estimator"},
        "left_out": [name for name, good in zip(pts["cases"], ok) if not good],
        **compare_laws(pts["D"][ok], pts["s"][ok], pts["s_se"][ok]),
    })
