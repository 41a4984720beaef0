# Owns: the clogging study's figures: the avalanche size distribution per D, the mean size against D, the three
# laws of <s>(D) fitted to it, the distributions scaled by their means. Not here: the fits (avalanche_laws.py),
# the driver and the declarations (figures/__init__.py's render and FIGURES), the thin command (clog_figures.py).
"""The clogging figures (studies whose merges pooled avalanches, [clog] enabled: merged/avalanches.csv)."""

from __future__ import annotations

import math

import numpy as np

from ..avalanche_laws import LAWS, avalanche_points, law_value
from ..data import Case, Study
from .kit import Figure, _no_data, _numbers, _series, dlabel, each_value

LAW_STYLE = {"exp_D": ("tab:blue", "--"), "exp_D2": ("tab:red", "-"), "power": ("tab:green", ":")}
LAW_TEX = {"exp_D": r"$A\,e^{aD}$", "exp_D2": r"$A\,e^{bD^2}$", "power": r"$A\,(D_c - D)^{-\gamma}$"}
CURVE_POINTS = 200  # [1] points of each fitted law's curve


def _avalanche_cases(st: Study) -> list[tuple[Case, np.ndarray]]:
    """The D sweep's cases whose merge pooled avalanches (merged/avalanches.csv: member,size), each with its
    pooled sizes sorted; [] for a study without clogging."""
    out = []
    for c in st.d_sweep():
        t = c.table("avalanches")
        if t is not None and "size" in t:
            out.append((c, np.sort(_numbers(t, "size"))))
    return out


def _survival(s: np.ndarray) -> list[tuple[float, float]]:
    """(value, P(S >= value)) at each distinct value of the sorted sample s."""
    return [(float(v), (len(s) - k) / len(s)) for k, v in enumerate(s) if k == 0 or v != s[k - 1]]


def fig_avalanche_sizes(st: Study, fits: dict) -> Figure | None:
    """The survival function P(S >= s) of the pooled avalanche sizes s per D, log-linear axes (an exponential
    tail, as in 2-D experiments, is a straight line)."""
    cases = _avalanche_cases(st)
    if not cases:
        return None
    rows, counts = [], {}
    for c, s in cases:
        counts[c.D] = len(s)
        rows += [[c.D, v, p] for v, p in _survival(s)]
    values = [c.D for c, _ in cases]

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(5.0, 3.8))
        drawn = False
        for D, col, _ in each_value(values):
            m = d["D"] == D
            if m.any():
                ax.step(d["size"][m], d["survival"][m], where="post", color=col,
                        label=f"{dlabel(D)} (n = {counts[D]})")
                drawn = True
        if not drawn:
            _no_data(ax)
        ax.set_yscale("log")
        ax.set_xlabel("avalanche size $s$ [grains]")
        ax.set_ylabel(r"$P(S \geq s)$")
        ax.set_title("avalanche sizes, pooled over members")
        if drawn:
            ax.legend(fontsize=8)
        return fig

    return Figure(["D", "size", "survival"], rows, draw)


def fig_avalanche_collapse(st: Study, fits: dict) -> Figure | None:
    """P(S >= x) against x / <s> for every D on one plot, <s> each D's mean of its pooled (complete, counted)
    avalanches: an exponential law, P = exp(-x / <s>), collapses onto one line whatever its mean."""
    cases = [(c, s) for c, s in _avalanche_cases(st) if len(s) and s.mean() > 0]
    if not cases:
        return None
    rows, counts = [], {}
    for c, s in cases:
        counts[c.D] = len(s)
        rows += [[c.D, v / s.mean(), p, s.mean()] for v, p in _survival(s)]
    values = [c.D for c, _ in cases]

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(5.0, 3.8))
        for D, col, mk in each_value(values):
            m = d["D"] == D
            ax.step(d["scaled_size"][m], d["survival"][m], where="post", color=col,
                    label=rf"{dlabel(D)} (n = {counts[D]}, $\langle s \rangle$ = {d['mean_size'][m][0]:.3g})")
        xs = np.linspace(0.0, max(1.0, float(np.nanmax(d["scaled_size"]))), CURVE_POINTS)
        ax.plot(xs, np.exp(-xs), color="0.3", ls="--", lw=1.2, label=r"$e^{-x/\langle s \rangle}$")
        ax.set_yscale("log")
        ax.set_xlabel(r"$x / \langle s \rangle$")
        ax.set_ylabel(r"$P(S \geq x)$")
        ax.set_title(r"avalanche sizes scaled by each $D$'s mean")
        ax.legend(fontsize=7.5)
        return fig

    return Figure(["D", "scaled_size", "survival", "mean_size"], rows, draw)


AVALANCHE_KEYS = ("avalanches", "mean_avalanche_size", "mean_avalanche_size_se", "clogging_probability",
                  "clogging_probability_se")


def fig_mean_avalanche(st: Study, fits: dict) -> Figure | None:
    """The mean avalanche size <s> +- s.e. against D on a log axis (merged/summary.json's keys; 1/<s> is the
    clogging probability per grain)."""
    cases = _avalanche_cases(st)
    if not cases:
        return None

    def num(summary, key):
        v = summary.get(key)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan

    rows = [[c.D, *(num(c.merged.summary, k) for k in AVALANCHE_KEYS)] for c, _ in cases]

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(5.0, 3.8))
        if not _series(ax, d["D"], d["mean_avalanche_size"], d["mean_avalanche_size_se"], colour="k", marker="o",
                       label=None, logy=True):
            _no_data(ax)
        ax.set_yscale("log")
        ax.set_xlabel(r"orifice width $D$ [d]")
        ax.set_ylabel(r"mean avalanche size $\langle s \rangle$ [grains]")
        ax.set_title(r"mean avalanche size ($\pm$ s.e.)")
        return fig

    return Figure(["D", *AVALANCHE_KEYS], rows, draw)


def _law_label(law: str, fit: dict, laws: dict) -> str:
    """The legend entry of one fitted law: its form, chi^2/dof, dAIC, and whether the data prefer it."""
    txt = LAW_TEX[law]
    if fit.get("dof", 0) <= 0:
        return txt + ": not ranked (no degree of freedom)"
    if fit.get("weighted") and fit.get("chi2") is not None:
        txt += rf": $\chi^2$ = {fit['chi2']:.2f} ({fit['dof']} dof)"
    da = (laws.get("delta_aic") or {}).get(law)
    if da is not None:
        txt += " (preferred)" if laws.get("preferred") == law else rf", $\Delta$AIC = {da:.1f}"
    return txt


def fig_avalanche_law(st: Study, fits: dict) -> Figure | None:
    """<s> +- s.e. against D (log axis) with the three laws fitted to it (fits.json's "avalanche_laws"): which
    the data prefer by AIC."""
    pts = avalanche_points(st)
    if not pts["cases"]:
        return None
    laws = fits.get("avalanche_laws") or {}
    models = laws.get("models") or {}

    def fitted(law, D):
        p = (models.get(law) or {}).get("params") or {}
        if any(p.get(k) is None for k in LAWS[law]["params"]):
            return np.full(np.shape(D), np.nan)
        return law_value(law, D, p)

    rows = np.column_stack([pts["D"], pts["s"], pts["s_se"], pts["avalanches"],
                            *(fitted(law, pts["D"]) for law in LAWS)]).tolist()

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        if not _series(ax, d["D"], d["s"], d["s_se"], colour="k", marker="o", label=r"$\langle s \rangle \pm$ s.e.",
                       logy=True, lw=0):
            _no_data(ax)
        ok = np.isfinite(d["s"]) & (d["s"] > 0)
        if ok.any():
            lo, hi = float(d["D"][ok].min()), float(d["D"][ok].max())
            xs = np.linspace(lo - 0.25, hi + 0.25, CURVE_POINTS)
            for law, (col, ls) in LAW_STYLE.items():
                if law in models:
                    ax.plot(xs, fitted(law, xs), color=col, ls=ls, lw=1.4, label=_law_label(law, models[law], laws))
        ax.set_yscale("log")
        ax.set_xlabel(r"orifice width $D$ [d]")
        ax.set_ylabel(r"mean avalanche size $\langle s \rangle$ [grains]")
        ax.set_title("censored mean (open avalanches counted)" if pts["estimator"].endswith("censored")
                     else "mean of the complete avalanches", fontsize=9)
        ax.legend(fontsize=7)
        return fig

    return Figure(["D", "s", "s_se", "avalanches", *LAWS], rows, draw)
