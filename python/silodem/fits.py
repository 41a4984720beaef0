"""Fits with standard errors (scipy.optimize.curve_fit).

- 2-D Beverloo law, W(D) = C sqrt(g) (D - k d)^(3/2), over a study's D sweep: W is each case's mass discharge
  rate (the mean over members of summary.json's discharge_mass_rate), weighted by its standard error over
  members (sd / sqrt(M)). With absolute weights the covariance is (J^T S^-1 J)^-1: the standard errors of C
  and k follow from the members' scatter alone; chi2/dof says whether the law fits within them. With one
  member per case there is no standard error: C and k are then an unweighted least-squares fit and their
  standard errors are NaN (`message` says so).
- Self-similar outlet profile (Janda et al., PRL 108, 248001, 2012), v_o(x_bar) = v_max (1 - x_bar^2)^nu,
  per D over the outlet row's bins with |x_bar| < 1 (the model is 0 at the edges, where grains still move),
  weighted by v_o_se the same way, except that each standard error is floored at the median of the
  profile's: a standard error from two members can be ~0 by chance, and one such bin would pin the curve.

A clogging study's <s>(D) laws (exponential in D, in D^2, power law) are silodem.avalanche_laws's, with the
same fitting.

Both report chi2/dof and `errors_scaled` = errors x sqrt(max(1, chi2/dof)) (the Birge ratio): when the
points scatter more than their standard errors say (few members, or a law that does not hold exactly),
those are the honest uncertainties; the figures quote them.

Units: d = rho = g = 1 unless the fields say otherwise (C then carries rho).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

NAN = float("nan")


def beverloo(D, C, k, g: float = 1.0, d: float = 1.0):
    """W = C sqrt(g) (D - k d)^(3/2); 0 where D <= k d."""
    D = np.asarray(D, dtype=float)
    return C * math.sqrt(g) * np.clip(D - k * d, 0.0, None) ** 1.5


def outlet_profile(x_bar, v_max, nu):
    """v_o = v_max (1 - x_bar^2)^nu; 0 for |x_bar| >= 1."""
    x_bar = np.asarray(x_bar, dtype=float)
    return v_max * np.clip(1.0 - x_bar**2, 0.0, None) ** nu


@dataclass
class FitResult:
    """Parameters with standard errors. weighted: the fit used the given standard errors (absolute sigma);
    chi2 and dof of the weighted residuals (NaN when unweighted); n points used; message: why a value is NaN
    or how the fit was made."""

    params: dict[str, float]
    errors: dict[str, float]
    errors_scaled: dict[str, float]
    covariance: list[list[float]]
    chi2: float
    dof: int
    n: int
    weighted: bool
    message: str

    def __getitem__(self, name: str) -> float:
        return self.params[name]

    def se(self, name: str) -> float:
        return self.errors[name]

    def to_json(self) -> dict:
        d = asdict(self)
        return _json_safe(d)


def _json_safe(obj):
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _nan_result(names: Sequence[str], n: int, message: str) -> FitResult:
    return FitResult(params={p: NAN for p in names}, errors={p: NAN for p in names},
                     errors_scaled={p: NAN for p in names}, covariance=[[NAN] * len(names) for _ in names], chi2=NAN, dof=max(0, n - len(names)), n=n,
                     weighted=False, message=message)


def _curve_fit(model, x, y, se, p0, bounds, names, what, floor_median=False):
    """Weighted (absolute sigma) when every se is finite and > 0, else unweighted with NaN errors.
    floor_median: each se is raised to at least the median se."""
    from scipy.optimize import curve_fit

    n = len(x)
    weighted = se is not None and len(se) == n and np.all(np.isfinite(se)) and np.all(se > 0)
    if weighted and floor_median:
        se = np.maximum(se, np.median(se))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # OptimizeWarning on dof = 0: the covariance is still J^T S^-1 J
        try:
            popt, pcov = curve_fit(model, x, y, p0=p0, sigma=se if weighted else None, absolute_sigma=weighted,
                                   bounds=bounds, maxfev=20000)
        except (RuntimeError, ValueError) as e:
            return _nan_result(names, n, f"{what}: the fit did not converge ({e})")
    params = dict(zip(names, map(float, popt)))
    if weighted:
        r = (y - model(x, *popt)) / se
        chi2 = float(np.sum(r * r))
        errors = dict(zip(names, map(float, np.sqrt(np.diag(pcov)))))
        dof = n - len(names)
        birge = math.sqrt(max(1.0, chi2 / dof)) if dof > 0 else 1.0
        scaled = {p: e * birge for p, e in errors.items()}
        cov = pcov.tolist()
        msg = f"{what}: weighted by the members' standard errors (absolute sigma"
        msg += ", each floored at their median)" if floor_median else ")"
    else:
        chi2 = NAN
        errors = {p: NAN for p in names}
        scaled = dict(errors)
        cov = [[NAN] * len(names) for _ in names]
        why = "one member per case" if se is None or np.all(~np.isfinite(se)) else "a standard error is missing or 0"
        msg = f"{what}: {why}, so no standard errors: unweighted least squares, errors NaN"
    return FitResult(params=params, errors=errors, errors_scaled=scaled, covariance=cov, chi2=chi2, dof=n - len(names), n=n,
                     weighted=bool(weighted), message=msg)


def _finite_points(x, y, se, inside=None):
    """x, y and se (None, or y's standard errors) as float arrays, kept where x and y are finite (and `inside`,
    a mask of x, holds)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    if inside is not None:
        keep &= inside(x)
    return x[keep], y[keep], None if se is None else np.asarray(se, dtype=float)[keep]


def fit_beverloo(D, W, W_se=None, g: float = 1.0, d: float = 1.0) -> FitResult:
    """Fits W = C sqrt(g) (D - k d)^(3/2). W_se: the standard errors of W (None or NaN: one member, then the
    errors are NaN). k may be negative (short runs can favour it) but stays below min(D)/d."""
    D, W, se = _finite_points(D, W, W_se)
    names = ("C", "k")
    if len(D) < 2:
        return _nan_result(names, len(D), f"Beverloo: {len(D)} orifice width(s) with a rate; a fit needs two")
    kmax = float(D.min()) / d * (1 - 1e-9)
    # Start: for k = 1 (or below min D), C in closed form.
    k0 = min(1.0, 0.5 * kmax)
    f = np.clip(D - k0 * d, 0, None) ** 1.5 * math.sqrt(g)
    C0 = float(np.dot(W, f) / np.dot(f, f)) if np.dot(f, f) > 0 else 1.0
    model = lambda x, C, k: beverloo(x, C, k, g, d)  # noqa: E731
    return _curve_fit(model, D, W, se, (C0, k0), ([0.0, -np.inf], [np.inf, kmax]), names, "Beverloo")


def fit_outlet_profile(x_bar, v, v_se=None) -> FitResult:
    """Fits v = v_max (1 - x_bar^2)^nu over the points with |x_bar| < 1 and finite v."""
    x, v, se = _finite_points(x_bar, v, v_se, inside=lambda x: np.abs(x) < 1.0 - 1e-9)
    names = ("v_max", "nu")
    if len(x) < 3:
        return _nan_result(names, len(x), f"outlet profile: {len(x)} bins with |x_bar| < 1; a fit needs three")
    p0 = (float(np.max(v)) if np.max(v) > 0 else 1.0, 0.5)
    return _curve_fit(outlet_profile, x, v, se, p0, ([0.0, 0.0], [np.inf, 20.0]), names, "outlet profile",
                      floor_median=True)


# ---------------------------------------------------------------- a study's fits


def beverloo_points(study) -> dict:
    """The D sweep's mass discharge rates: D, W (mean over members), W_se (sd/sqrt(M), NaN for one member),
    members."""
    Ds, Ws, SEs, Ms = [], [], [], []
    for c in study.d_sweep():
        w = c.member_values("discharge_mass_rate")
        w = w[np.isfinite(w)]
        if w.size == 0:
            continue
        Ds.append(c.D)
        Ws.append(float(np.mean(w)))
        SEs.append(float(np.std(w, ddof=1) / math.sqrt(w.size)) if w.size > 1 else NAN)
        Ms.append(int(w.size))
    return {"D": np.asarray(Ds), "W": np.asarray(Ws), "W_se": np.asarray(SEs), "members": np.asarray(Ms)}


def _grid_constants(case) -> tuple[float, float]:
    a = case.merged.fields.attrs
    return float(a.get("gravity", 1.0)), float(a.get("diameter", 1.0))


def study_fits(study) -> dict:
    """Both fits for a study: {"beverloo": {...}, "outlet_profile": {"D<D>": {...}}} (JSON-ready), and for a
    clogging study "avalanche_laws" (silodem.avalanche_laws: the three laws of <s>(D) and which the data prefer)."""
    out: dict = {}
    pts = beverloo_points(study)
    g, d = _grid_constants(study.d_sweep()[0]) if study.d_sweep() else (1.0, 1.0)
    if len(pts["D"]) == 0:
        bev = _nan_result(("C", "k"), 0, "Beverloo: no case of the D sweep has a discharge rate")
    else:
        bev = fit_beverloo(pts["D"], pts["W"], pts["W_se"], g=g, d=d)
    out["beverloo"] = {
        "model": "W = C sqrt(g) (D - k d)^(3/2), W the mass discharge rate (rho = g = d = 1)",
        "H": study.orifice_sweep_height, "g": g, "d": d,
        "points": _json_safe({k: v.tolist() for k, v in pts.items()}),
        **bev.to_json(),
    }
    prof = {}
    for c in study.d_sweep():
        t = c.table("outlet_velocity")
        if t is None:
            continue
        r = fit_outlet_profile(t["x_bar"].to_numpy(), t["v_o"].to_numpy(), t["v_o_se"].to_numpy())
        prof[c.name] = {"D": c.D, "H": c.H, "members": c.members, **r.to_json()}
    out["outlet_profile"] = {
        "model": "v_o(x_bar) = v_max (1 - x_bar^2)^nu (Janda et al. 2012), bins with |x_bar| < 1 of the y = 0 row",
        "cases": prof,
    }
    from .avalanche_laws import study_avalanche_laws  # it imports this module's fitting

    laws = study_avalanche_laws(study)
    if laws is not None:  # a clogging study; any other study's fits.json is what it was
        out["avalanche_laws"] = laws
    return out
