# Owns: the paper's curves: Figs. 2, 4-10, S1, S2 (outlet profiles, centreline, I profiles, the equi-inertial
# curves), the Beverloo law and mu(I). Not here: the maps (maps.py), the kit (kit.py), the fits (silodem.fits).
"""The paper's figures drawn as curves over the study's sweeps, from the cases' merged/tables/."""

from __future__ import annotations

import math

import numpy as np

from ..data import Study
from .kit import (CENTRELINE_TOP, MATCH_TOL, TEX, XBAR, Figure, SweepRows, _colours, _g, _log_minor_labels,
                  _no_data, _numbers, _series, dlabel, each_value, hlabel, ilabel, per_value, sweep_rows)

INSET_TOP = 5.0       # [d] Fig. 5's inset: the first five diameters
MAIN_I = (0.0015, 0.1, 0.3)
S1_I = (0.0025, 0.005, 0.01)
S2_I = (0.05, 0.15, 0.2, 0.25)
FIG6A_Y = (0, 1, 2, 3, 4, 5)
FIG6B_Y = (6, 8, 10, 15, 20, 30)
EQUI_COLS = ("h_e", "h_e_se", "v_e", "v_e_se", "v_hat_e", "v_bar_e", "v_r", "v_hat_r", "v_bar_r")


def fig2(st: Study, fits: dict) -> Figure | None:
    sw = sweep_rows(st.h_sweep(), "H", "outlet_velocity", ["x_bar", "v_o", "v_o_se"])
    if not sw.values:
        return None

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(6, 4.4))
        drawn = per_value(ax, d, "H", sw.values, "x_bar", "v_o", "v_o_se", label=hlabel)
        if not drawn:
            _no_data(ax)
        ax.set_xlim(-1.1, 1.1)
        ax.set_xlabel(XBAR)
        ax.set_ylabel(TEX["v_o"])
        ax.set_title(rf"$D = {_g(st.height_sweep_orifice)}$ (mean $\pm$ s.e.)")
        if drawn:
            ax.legend(loc="lower center")
        return fig

    return Figure(sw.columns, sw.rows, draw)



def fig4(st: Study, fits: dict) -> Figure | None:
    sw = sweep_rows(st.d_sweep(), "D", "outlet_velocity", ["x_bar", "v_o", "v_o_se", "v_bar_o", "v_bar_o_se"])
    if not sw.values:
        return None
    prof = (fits.get("outlet_profile") or {}).get("cases", {})
    g = 1.0
    cases = {c.D: c for c in st.d_sweep()}
    if cases:
        g = float(next(iter(cases.values())).merged.fields.attrs.get("gravity", 1.0))

    def draw(plt, d):
        from ..fits import outlet_profile

        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
        drawn = False
        xf = np.linspace(-1, 1, 201)
        for D, col, mk in each_value(sw.values):  # per D: its points in (a) and (b), then its fitted line
            m = d["D"] == D
            drawn |= _series(a, d["x_bar"][m], d["v_o"][m], d["v_o_se"][m], colour=col, marker=mk, label=None, lw=0)
            _series(b, d["x_bar"][m], d["v_bar_o"][m], d["v_bar_o_se"][m], colour=col, marker=mk, label=dlabel(D))
            f = prof.get(cases[D].name) if D in cases else None
            if f and f.get("params") and f["params"].get("nu") is not None and f["params"].get("v_max") is not None:
                vm, nu = f["params"]["v_max"], f["params"]["nu"]
                se = f.get("errors_scaled", {}).get("nu")
                sv = f.get("errors_scaled", {}).get("v_max")
                lab = (rf"$D = {_g(D)}$: $v_\mathrm{{max}} = {vm:.2f}" + (rf" \pm {sv:.2f}$" if sv is not None else "$")
                       + rf", $\nu = {nu:.2f}" + (rf" \pm {se:.2f}$" if se is not None else "$"))
                a.plot(xf, outlet_profile(xf, vm, nu), color=col, lw=1.3, label=lab)
                b.plot(xf, outlet_profile(xf, vm, nu) / math.sqrt(g * D), color=col, lw=0.8, ls=":", alpha=0.8)
        a.set_title(r"(a) lines: $v_o = v_\mathrm{max}\,(1-\bar{x}^2)^\nu$ fitted on $|\bar{x}| < 1$ ($\pm$ s.e.)")
        b.set_title(r"(b) symbols: mean $\pm$ s.e.")
        for ax in (a, b):
            ax.set_xlim(-1.1, 1.1)
            ax.set_xlabel(XBAR)
        a.set_ylabel(TEX["v_o"])
        b.set_ylabel(TEX["v_bar_o"])
        if not drawn:
            _no_data(a)
            _no_data(b)
        else:
            a.legend(loc="lower center", fontsize=7.5)
            b.legend(loc="lower center")
        return fig

    return Figure(sw.columns, sw.rows, draw)


def fig5(st: Study, fits: dict) -> Figure | None:
    sw = sweep_rows(st.d_sweep(), "D", "centreline", ["y", "v_bar", "v", "v_se"], keep=lambda t: t["y"] >= 0)
    if not sw.values:
        return None

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        inset = ax.inset_axes([0.47, 0.42, 0.5, 0.5])
        drawn = per_value(ax, d, "D", sw.values, "y", "v_bar", label=dlabel, ms=3.5)
        per_value(inset, d, "D", sw.values, "y", "v_bar", where=d["y"] <= INSET_TOP + 1e-9, ms=3.5)
        ymax = float(np.nanmax(d["y"])) if len(d["y"]) else CENTRELINE_TOP
        ax.set_xlim(0, min(CENTRELINE_TOP, ymax))
        inset.set_xlim(0, INSET_TOP)
        inset.tick_params(labelsize=7.5)
        inset.set_xlabel(TEX["y"], fontsize=8, labelpad=1)
        inset.set_ylabel(TEX["v_bar"], fontsize=8, labelpad=1)
        ax.set_xlabel(TEX["y"])
        ax.set_ylabel(TEX["v_bar"] + r" at $\bar{x} = 0$")
        if drawn:
            ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        else:
            _no_data(ax)
        return fig

    return Figure(sw.columns, sw.rows, draw)


def fig6(st: Study, fits: dict) -> Figure | None:
    base = st.base()
    if base is None:
        return None
    t = base.table("field")
    if t is None:
        return None
    x, y, I = (t[c].to_numpy(dtype=float) for c in ("x", "y", "I"))
    xb = 2.0 * x / base.D
    rows, ya, yb = [], [], []
    for ys, used in ((FIG6A_Y, ya), (FIG6B_Y, yb)):
        for yy in ys:
            with np.errstate(invalid="ignore"):
                m = (np.abs(y - yy) < MATCH_TOL) & (np.abs(xb) <= 1.0 + MATCH_TOL) & (I > 0)
            if m.any():
                used.append(yy)
                rows += [[float(yy), a, b] for a, b in zip(xb[m], I[m])]
    if not rows:
        return None

    def draw(plt, d):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
        for ax, used, letter in ((axes[0], ya, "(a)"), (axes[1], yb, "(b)")):
            drawn = per_value(ax, d, "y", used, "x_bar", "I", tol=MATCH_TOL, label=lambda yy: rf"$y = {_g(yy)}$",
                              logy=True)
            ax.set_yscale("log")
            _log_minor_labels(ax.yaxis)
            ax.set_xlim(-1.1, 1.1)
            ax.set_xlabel(XBAR)
            ax.set_ylabel(TEX["I"])
            ax.set_title(f"{letter} {base.name}" if letter == "(a)" else letter)
            if drawn:
                ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
            else:
                _no_data(ax)
        return fig

    return Figure(["y", "x_bar", "I"], rows, draw)


def _equi_rows(st: Study, extra=()) -> SweepRows:
    """equi_inertial.csv over the D sweep: EQUI_COLS, then `extra` (a figure's own error columns, after the
    columns every equi-inertial figure has always written); a column a table lacks is NaN."""
    cols = (*EQUI_COLS, *extra)
    return sweep_rows(st.d_sweep(), "D", "equi_inertial", ["I_star", "x_bar", *cols], optional=cols)


def _equi_figure(st: Study, extra, draw) -> Figure | None:
    """The Figure of _equi_rows(st, extra) drawn by draw(plt, d, ds) (ds: the D values), or None without rows."""
    sw = _equi_rows(st, extra)
    if not sw.values:
        return None
    return Figure(sw.columns, sw.rows, lambda plt, d: draw(plt, d, sw.values))


def _equi_panel(ax, d, ds, istar, col, err, letter, legend):
    drawn = per_value(ax, d, "D", ds, "x_bar", col, err, where=np.abs(d["I_star"] - istar) < MATCH_TOL,
                      label=dlabel)
    ax.set_xlim(-1.1, 1.1)
    ax.set_xlabel(XBAR)
    ax.set_ylabel(TEX[col])
    ax.set_title(f"({letter}) {ilabel(istar)}")
    if not drawn:
        _no_data(ax)
    return drawn


def _legend_from(fig, axes, ds, ax_for_legend):
    """The D legend beside `ax_for_legend`, from the first panel that drew every D."""
    for ax in axes:
        h, l = ax.get_legend_handles_labels()
        if len(l) == len(ds):
            ax_for_legend.legend(h, l, loc="center left", bbox_to_anchor=(1.02, 0.5))
            return
    handles, labels = [], []
    for ax in axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    if handles:
        ax_for_legend.legend(handles, labels, loc="center left", bbox_to_anchor=(1.02, 0.5))


def equi_figure(istars, top, top_err, bottom, bottom_err=None):
    """The function of a 2-row figure of equi_inertial.csv: `top` (+- top_err) over `bottom` (+- bottom_err), at
    each I* of istars. An error column not in EQUI_COLS is added to the figure's CSV after them."""
    extra = tuple(e for e in (top_err, bottom_err) if e is not None and e not in EQUI_COLS)

    def draw(plt, d, ds):
        n = len(istars)
        fig, axes = plt.subplots(2, n, figsize=(3.9 * n + 1.2, 7.2), squeeze=False)
        for i, istar in enumerate(istars):
            _equi_panel(axes[0, i], d, ds, istar, top, top_err, chr(ord("a") + i), False)
            _equi_panel(axes[1, i], d, ds, istar, bottom, bottom_err, chr(ord("a") + n + i), False)
        _legend_from(fig, list(axes.flat), ds, axes[0, n - 1])
        return fig

    return lambda st, fits: _equi_figure(st, extra, draw)


FIG9_ERRORS = ("v_hat_r_se", "v_bar_r_se")


def fig9(st: Study, fits: dict) -> Figure | None:
    def draw(plt, d, ds):
        n = len(MAIN_I)
        fig, axes = plt.subplots(1, n, figsize=(3.9 * n + 1.2, 4.6))
        for i, istar in enumerate(MAIN_I):
            ax = axes[i]
            drawn = _equi_panel(ax, d, ds, istar, "v_hat_r", "v_hat_r_se", chr(ord("a") + i), False)
            if not drawn:
                continue
            # Room for the inset at the top: the main curves use the lower 55 %.
            m = np.abs(d["I_star"] - istar) < MATCH_TOL
            top = np.nanmax(np.where(m, d["v_hat_r"], np.nan))
            bottom = min(0.0, float(np.nanmin(np.where(m, d["v_hat_r"], np.nan))))
            ax.set_ylim(bottom, bottom + (top - bottom) * 1.85)
            inset = ax.inset_axes([0.2, 0.6, 0.6, 0.36])
            ok = per_value(inset, d, "D", ds, "x_bar", "v_bar_r", "v_bar_r_se", where=m, ms=2.5, lw=0.9)
            inset.set_xlim(-1.1, 1.1)
            inset.tick_params(labelsize=7)
            inset.set_ylabel(TEX["v_bar_r"], fontsize=8, labelpad=1)
            inset.grid(False)
            if not ok:
                _no_data(inset)
        _legend_from(fig, list(axes), ds, axes[n - 1])
        return fig

    return _equi_figure(st, FIG9_ERRORS, draw)


def fig10(st: Study, fits: dict) -> Figure | None:
    sw = sweep_rows(st.d_sweep(), "D", "equi_inertial", ["I_star", "v_hat_r", "v_bar_r"],
                    keep=lambda t: np.abs(_numbers(t, "x_bar")) < MATCH_TOL)
    if not sw.values:
        return None

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(6, 4.4))
        drawn = per_value(ax, d, "D", sw.values, "I_star", "v_hat_r", label=dlabel, logx=True)
        ax.set_xscale("log")
        ax.set_xlabel(TEX["I"])
        ax.set_ylabel(TEX["v_hat_r"] + r" at $\bar{x} = 0$")
        if drawn:
            ax.legend(loc="upper left")
        else:
            _no_data(ax)
        return fig

    return Figure(sw.columns, sw.rows, draw)


def fig_beverloo(st: Study, fits: dict) -> Figure | None:
    from ..fits import beverloo, beverloo_points

    pts = beverloo_points(st)
    if len(pts["D"]) == 0:
        return None
    bev = fits.get("beverloo") or {}
    p = bev.get("params") or {}
    C, k = p.get("C"), p.get("k")
    g, dd = float(bev.get("g", 1.0)), float(bev.get("d", 1.0))
    have_fit = C is not None and k is not None
    fit_vals = beverloo(pts["D"], C, k, g, dd) if have_fit else np.full(len(pts["D"]), np.nan)
    rows = [[a, b, c, e] for a, b, c, e in zip(pts["D"], pts["W"], pts["W_se"], fit_vals)]

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(6, 4.4))
        se = np.where(np.isfinite(d["W_se"]), d["W_se"], np.nan)
        ax.errorbar(d["D"], d["W"], yerr=np.nan_to_num(se), fmt="o", color=_colours(1)[0], ms=5, capsize=3,
                    label=r"simulation (mean $\pm$ s.e. over members)")
        if have_fit:
            lo = max(0.0, float(d["D"].min()) - 1.0, k * dd)
            xs = np.linspace(lo, float(d["D"].max()) + 1.0, 200)
            e = bev.get("errors_scaled") or {}
            sC, sk = e.get("C"), e.get("k")
            txt = (rf"$C = {C:.3f}" + (rf" \pm {sC:.3f}$" if sC is not None else "$") + ", "
                   + rf"$k = {k:.2f}" + (rf" \pm {sk:.2f}$" if sk is not None else "$"))
            if bev.get("weighted") and bev.get("dof", 0) > 0 and bev.get("chi2") is not None:
                txt += rf", $\chi^2/\nu = {bev['chi2'] / bev['dof']:.2f}$"
            elif not bev.get("weighted"):
                txt += " (unweighted: one member, no s.e.)"
            ax.plot(xs, beverloo(xs, C, k, g, dd), color="tab:orange", lw=1.8,
                    label=r"$W = C\sqrt{g}\,(D - k d)^{3/2}$" + "\n" + txt)
            ax.set_xlim(max(0.0, float(d["D"].min()) - 1.0), float(d["D"].max()) + 1.0)
        ax.set_xlabel(TEX["D"])
        ax.set_ylabel(r"$W$ (mass per unit time, $\rho = g = d = 1$)")
        ax.set_title(rf"discharge rate at $H = {_g(st.orifice_sweep_height)}$")
        ax.legend(loc="upper left")
        return fig

    return Figure(["D", "W", "W_se", "W_fit"], rows, draw)


def fig_mu_i(st: Study, fits: dict) -> Figure | None:
    sw = sweep_rows(st.d_sweep(), "D", "field", ["I", "mu"], needs=("mu",),
                    keep=lambda t: (_numbers(t, "I") > 0) & np.isfinite(_numbers(t, "mu")) & (_numbers(t, "y") >= 0))
    if not sw.rows:
        return None

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(6, 4.4))
        for D, col, _ in each_value(sw.values):
            m = d["D"] == D
            if m.any():
                ax.scatter(d["I"][m], d["mu"][m], s=6, color=col, alpha=0.6, lw=0, label=dlabel(D))
        ax.set_xscale("log")
        ax.set_xlim(1e-4, 2)
        ax.set_ylim(bottom=0)
        ax.set_xlabel(TEX["I"])
        ax.set_ylabel(TEX["mu"])
        ax.set_title("stress ratio, every trusted bin of the D sweep")
        ax.legend(loc="upper left", markerscale=2.5)
        return fig

    return Figure(sw.columns, sw.rows, draw)

