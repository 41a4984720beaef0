"""The study's figures in matplotlib: `python3 -m silodem.figures DIR` (what `silodem figures DIR` runs).

For each figure it writes DIR/figures/<name>.csv (the points drawn, in long form; the columns `silodem
figures` has always written), <name>.png and <name>.pdf, and DIR/figures/fits.json (silodem.fits: the 2-D
Beverloo law over the D sweep, the outlet profile per D). Without matplotlib it writes the CSVs and
fits.json, says on stderr what is missing and exits with status 1; a folder it cannot read exits with 2.

Each figure is declared once, in FIGURES (its name, its caption in report.html, its function); the list
that ends this docstring is made from it.
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .avalanche_figures import (AVALANCHE_KEYS, fig_avalanche_collapse, fig_avalanche_law,  # noqa: F401
                                fig_avalanche_sizes, fig_mean_avalanche)
from .data import Case, Study, load_study, read_csv, read_toml
from .errors import MissingFileError, OutputWriteError, SilodemDataError
from .figure_kit import (DPI, MARKERS, TEX, XBAR, Figure, SweepRows, _cell, _colours, _g,  # noqa: F401
                         _log_minor_labels, _no_data, _numbers, _series, _style, dlabel, each_value, hlabel, ilabel,
                         per_value, sweep_rows, write_atomic)
from .sweeps import load_sweep, sweep_keys

MATCH_TOL = 1e-6      # [1] tolerance when a figure selects rows by I* or x_bar (values are decimal)
MAP_TOP = 50.0        # [d] Fig. 3 shows y up to 50, as the paper's caption says
CENTRELINE_TOP = 60.0  # [d] Fig. 5's y range
INSET_TOP = 5.0       # [d] Fig. 5's inset: the first five diameters
MAIN_I = (0.0015, 0.1, 0.3)
S1_I = (0.0025, 0.005, 0.01)
S2_I = (0.05, 0.15, 0.2, 0.25)
FIG6A_Y = (0, 1, 2, 3, 4, 5)
FIG6B_Y = (6, 8, 10, 15, 20, 30)
EQUI_COLS = ("h_e", "h_e_se", "v_e", "v_e_se", "v_hat_e", "v_bar_e", "v_r", "v_hat_r", "v_bar_r")
I_QUASI_STATIC = 1e-3  # [1] da Cruz et al. 2005: quasi-static I <= 1e-3 < dense <= 0.1 < rapid
I_RAPID = 0.1

# ---------------------------------------------------------------- the figures


def fig1(st: Study, fits: dict) -> Figure | None:
    case = st.base() or (st.cases[0] if st.cases else None)
    if case is None or not case.member_dirs:
        return None
    member = case.member_dirs[0]
    if not (member / "snapshot.csv").exists():
        return None
    t = read_csv(member / "snapshot.csv")
    W, D = 40.0, case.D
    try:
        cfg = read_toml(member / "config.toml")
        W = float(cfg.get("silo", {}).get("width", W))
        D = float(cfg.get("silo", {}).get("orifice_width", D))
    except SilodemDataError:
        pass
    rows = t[["x", "y", "r", "reinserted"]].to_numpy(dtype=float).tolist()
    ytop = float(np.nanmax(t["y"] + t["r"])) if len(t) else 0.0
    exit_depth = float(case.merged.fields.attrs.get("exit_depth", 2.0))

    def draw(plt, d):
        from matplotlib.collections import EllipseCollection

        aspect = (ytop + 8) / (W + 4)
        fig, ax = plt.subplots(figsize=(4.6, float(np.clip(4.6 * aspect + 0.6, 3.5, 16))))
        cols = np.where(d["reinserted"] > 0.5, "#2ca02c", "#c8a060")
        ec = EllipseCollection(2 * d["r"], 2 * d["r"], np.zeros_like(d["r"]), units="xy",
                               offsets=np.column_stack([d["x"], d["y"]]), offset_transform=ax.transData,
                               facecolors=cols, edgecolors="#555555", linewidths=0.25)
        ax.add_collection(ec)
        wall = dict(color="black", lw=2, solid_capstyle="butt")
        ax.plot([-W / 2, -D / 2], [0, 0], **wall)
        ax.plot([D / 2, W / 2], [0, 0], **wall)
        ax.plot([-W / 2, -W / 2], [0, ytop + 2], **wall)
        ax.plot([W / 2, W / 2], [0, ytop + 2], **wall)
        ax.annotate("", xy=(W / 2 - 4, ytop * 0.8 - 8), xytext=(W / 2 - 4, ytop * 0.8),
                    arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=2))
        ax.text(W / 2 - 3, ytop * 0.8 - 4, r"$g$", color="tab:red", fontsize=13)
        ax.set_xlim(-W / 2 - 2, W / 2 + 2)
        ax.set_ylim(-exit_depth - 4, ytop + 2)
        ax.set_aspect("equal")
        ax.grid(False)
        ax.set_xlabel(TEX["x"])
        ax.set_ylabel(TEX["y"])
        ax.set_title(f"snapshot, {case.name} (reinserted grains green)")
        return fig

    return Figure(["x", "y", "r", "reinserted"], rows, draw)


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


def _grid_of(x: np.ndarray, y: np.ndarray):
    """The regular grid the (x, y) rows lie on: (xs, ys, index of each row into (ny, nx)) or None."""
    xs, ys = np.unique(x), np.unique(y)
    if xs.size < 2 or ys.size < 2:
        return None
    if not (np.allclose(np.diff(xs), xs[1] - xs[0]) and np.allclose(np.diff(ys), ys[1] - ys[0])):
        return None
    ix = np.searchsorted(xs, x)
    iy = np.searchsorted(ys, y)
    return xs, ys, iy, ix


def _base_case_map(st: Study):
    """The base case and its field.csv rows with -1 <= y <= MAP_TOP (Fig. 3's window), or (None, None)."""
    base = st.base()
    t = base.table("field") if base is not None else None
    if t is None:
        return None, None
    t = t[(t["y"] <= MAP_TOP) & (t["y"] >= -1.0)]
    return (base, t) if len(t) else (None, None)


def _map_axes(plt, d, title_a: str, title_b: str):
    """Two map panels side by side, sized to the window of the rows d (x, y), labelled and titled, and the grid
    the rows lie on: (fig, a, b, grid); grid None (both panels say "no data") when the rows are not one."""
    grid = _grid_of(d["x"], d["y"])
    ratio = (np.ptp(d["y"]) + 1) / (np.ptp(d["x"]) + 1) if len(d["x"]) else 1.0
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, float(np.clip(4.0 * ratio + 0.9, 3.5, 12))))
    for ax in (a, b):
        ax.set_xlabel(TEX["x"])
        ax.set_ylabel(TEX["y"])
        ax.grid(False)
    a.set_title(title_a)
    b.set_title(title_b)
    if grid is None:
        _no_data(a)
        _no_data(b)
    return fig, a, b, grid


def _map_planes(d, grid, axes, *cols):
    """The bin edges (xe, ye) and each column of d as a (ny, nx) plane (NaN where no row), with every axis of
    `axes` set to the grid's window at equal aspect."""
    xs, ys, iy, ix = grid
    w = xs[1] - xs[0]
    planes = []
    for col in cols:
        p = np.full((ys.size, xs.size), np.nan)
        p[iy, ix] = d[col]
        planes.append(p)
    xe = np.concatenate([xs - w / 2, [xs[-1] + w / 2]])
    ye = np.concatenate([ys - w / 2, [ys[-1] + w / 2]])
    for ax in axes:
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(-0.5 if ye[0] < -0.5 else ye[0], ye[-1])
        ax.set_aspect("equal")
    return xe, ye, planes


def _speed_panel(fig, ax, xe, ye, V) -> bool:
    """|v| as a map with its colour bar; False (and nothing drawn) when no bin has a value."""
    if not np.isfinite(V).any():
        return False
    m = ax.pcolormesh(xe, ye, np.ma.masked_invalid(V), cmap="viridis", shading="flat", vmin=0,
                      vmax=float(np.nanmax(V)))
    fig.colorbar(m, cax=ax.inset_axes([1.03, 0.0, 0.045, 1.0]), label=r"$|\mathbf{v}|\ [\sqrt{gd}]$")
    return True


def _base_lines(axes, xe, D) -> None:
    for ax in axes:  # the base and the orifice
        ax.plot([xe[0], -D / 2], [0, 0], color="black", lw=2.5, solid_capstyle="butt")
        ax.plot([D / 2, xe[-1]], [0, 0], color="black", lw=2.5, solid_capstyle="butt")


def _inertial_panel(fig, b, xe, ye, I, D) -> None:
    from matplotlib.colors import LogNorm

    Ipos = np.where(I > 0, I, np.nan)
    if not np.isfinite(Ipos).any():
        _no_data(b)
        return
    m = b.pcolormesh(xe, ye, np.ma.masked_invalid(Ipos), cmap="cividis", shading="flat",
                     norm=LogNorm(vmin=1e-4, vmax=1.0))
    cb = fig.colorbar(m, cax=b.inset_axes([1.03, 0.0, 0.045, 1.0]), label=r"$I$")
    for lim in (I_QUASI_STATIC, I_RAPID):
        cb.ax.axhline(lim, color="white", lw=1.5)
    for text, lo, hi in (("quasi-static", 1e-4, I_QUASI_STATIC), ("dense", I_QUASI_STATIC, I_RAPID),
                         ("rapid", I_RAPID, 1.0)):
        cb.ax.text(0.5, math.sqrt(lo * hi), text, rotation=90, ha="center", va="center", fontsize=7,
                   color="white" if lo < 1e-2 else "black", transform=cb.ax.get_yaxis_transform())
    for xd in (-D / 2, D / 2):
        b.axvline(xd, color="white", ls="--", lw=1.1)


def fig3(st: Study, fits: dict) -> Figure | None:
    base, t = _base_case_map(st)
    if base is None:
        return None
    x, y, v = (t[c].to_numpy(dtype=float) for c in ("x", "y", "v"))
    with np.errstate(invalid="ignore"):
        arrow = ((np.fmod(np.abs(np.round(x)), 2.0) == 0) & (np.fmod(np.abs(np.round(y)), 2.0) == 0)
                 & np.isfinite(v) & (v > 0))
    rows = np.column_stack([t[["x", "y", "v", "vx", "vy", "I"]].to_numpy(dtype=float), arrow.astype(float)]).tolist()
    D = base.D

    def draw(plt, d):
        fig, a, b, grid = _map_axes(plt, d, rf"(a) $|\mathbf{{v}}|$ and streamlines, {base.name}",
                                    r"(b) inertial number $I$")
        if grid is None:
            return fig
        xs, ys = grid[0], grid[1]
        xe, ye, (V, VX, VY, I) = _map_planes(d, grid, (a, b), "v", "vx", "vy", "I")
        if _speed_panel(fig, a, xe, ye, V):
            U, Vy = np.ma.masked_invalid(VX), np.ma.masked_invalid(VY)
            mask = U.mask | Vy.mask
            U = np.ma.array(U.filled(0.0), mask=mask)
            Vy = np.ma.array(Vy.filled(0.0), mask=mask)
            a.streamplot(xs, ys, U, Vy, color="white", linewidth=0.8, density=(1.0, 1.6 * (ys.size / xs.size) ** 0.5),
                         arrowsize=0.8, broken_streamlines=True)
        else:
            _no_data(a)
        _inertial_panel(fig, b, xe, ye, I, D)
        _base_lines((a, b), xe, D)
        return fig

    return Figure(["x", "y", "v", "vx", "vy", "I", "arrow"], rows, draw)


REL_ERROR_RANGE = (1e-3, 1.0)  # [1] the colour range of Fig. 3's relative error map (0.1 % to 100 %)


def fig3_v_error(st: Study, fits: dict) -> Figure | None:
    """Beside Fig. 3's mean |v|: its relative standard error v_se / |v| over the members (fields.h5's
    /fields_se/v), on the same window. None for a base case of one member (no standard error)."""
    base, t = _base_case_map(st)
    if base is None:
        return None
    f = base.merged.fields
    win = f.sel(y=slice(-1.0, MAP_TOP))
    v, se = win["v"].values, win["v_se"].values
    if not np.isfinite(se).any():
        return None
    X, Y = np.meshgrid(win["x"].values, win["y"].values)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(v > 0, se / v, np.nan)
    rows = np.column_stack([X.ravel(), Y.ravel(), v.ravel(), se.ravel(), rel.ravel()]).tolist()
    D, members = base.D, base.members

    def draw(plt, d):
        from matplotlib.colors import LogNorm

        fig, a, b, grid = _map_axes(plt, d, rf"(a) mean $|\mathbf{{v}}|$, {base.name}", r"(b) relative standard "
                                    rf"error $v_\mathrm{{se}} / |\mathbf{{v}}|$ ({members} members)")
        if grid is None:
            return fig
        xe, ye, (V, R) = _map_planes(d, grid, (a, b), "v", "v_rel_se")
        if not _speed_panel(fig, a, xe, ye, V):
            _no_data(a)
        Rpos = np.where(R > 0, R, np.nan)
        if np.isfinite(Rpos).any():
            m = b.pcolormesh(xe, ye, np.ma.masked_invalid(Rpos), cmap="magma", shading="flat",
                             norm=LogNorm(*REL_ERROR_RANGE))
            fig.colorbar(m, cax=b.inset_axes([1.03, 0.0, 0.045, 1.0]), label=r"$v_\mathrm{se} / |\mathbf{v}|$")
        else:
            _no_data(b)
        _base_lines((a, b), xe, D)
        return fig

    return Figure(["x", "y", "v", "v_se", "v_rel_se"], rows, draw)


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
        from .fits import outlet_profile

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

    def make(st: Study, fits: dict) -> Figure | None:
        sw = _equi_rows(st, extra)
        ds = sw.values
        if not ds:
            return None

        def draw(plt, d):
            n = len(istars)
            fig, axes = plt.subplots(2, n, figsize=(3.9 * n + 1.2, 7.2), squeeze=False)
            for i, istar in enumerate(istars):
                _equi_panel(axes[0, i], d, ds, istar, top, top_err, chr(ord("a") + i), False)
                _equi_panel(axes[1, i], d, ds, istar, bottom, bottom_err, chr(ord("a") + n + i), False)
            _legend_from(fig, list(axes.flat), ds, axes[0, n - 1])
            return fig

        return Figure(sw.columns, sw.rows, draw)

    return make


FIG9_ERRORS = ("v_hat_r_se", "v_bar_r_se")


def fig9(st: Study, fits: dict) -> Figure | None:
    sw = _equi_rows(st, FIG9_ERRORS)
    ds = sw.values
    if not ds:
        return None

    def draw(plt, d):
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

    return Figure(sw.columns, sw.rows, draw)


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
    from .fits import beverloo, beverloo_points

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


# ---------------------------------------------------------------- the sweeps of other config keys ([study.sweeps])


def _sweep_keys(st: Study) -> list[str]:
    return sweep_keys(st.path)


def _sweep_of(st: Study, key: str):
    """The sweep's Dataset (silodem.sweeps), or None when none of its values is merged yet."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # values not merged yet are left out (attrs["skipped"])
        try:
            return load_sweep(st.path, key)
        except MissingFileError:
            return None


def _sweep_x(ds) -> tuple[np.ndarray, list[str]]:
    """Each value's position on the x axis (the value; for true/false and strings its index in the config's
    order, with the labels as tick labels) and the labels."""
    key = ds.attrs["key"]
    labels = [str(v) for v in ds["label"].values]
    numeric = ds[key].dtype.kind in "fiu"
    return (ds[key].values.astype(float) if numeric else np.arange(len(labels), dtype=float)), labels


def _sweep_title(ds) -> str:
    """"contact.mu_p, base case D14-H250 (0.4)", or the key alone without study.json."""
    base = ds.attrs.get("base")
    if base is None:
        return ds.attrs["key"]
    shown = str(base).lower() if isinstance(base, bool) else f"{base:g}" if isinstance(base, float) else str(base)
    return f"{ds.attrs['key']}, base case {ds.attrs.get('base_case')} ({shown})"


def sweep_rate(st: Study, fits: dict, key: str) -> Figure | None:
    """The discharge rate (grains per unit time) against the swept value, mean +- s.e. over members."""
    ds = _sweep_of(st, key)
    if ds is None:
        return None
    x, labels = _sweep_x(ds)
    cols = ["discharge_rate", "discharge_rate_se", "discharge_mass_rate", "discharge_mass_rate_se", "members"]
    rows = np.column_stack([x, *(ds[c].values.astype(float) for c in cols)]).tolist()

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(4.8, 3.6))
        if not _series(ax, d["value"], d["discharge_rate"], d["discharge_rate_se"], colour="tab:blue", marker="o",
                       label=None):
            _no_data(ax)
        if labels and ds[key].dtype.kind not in "fiu":
            ax.set_xticks(x, labels)
        ax.set_xlabel(key)
        ax.set_ylabel(r"discharge rate [grains per $\sqrt{d/g}$]")
        ax.set_title(_sweep_title(ds), fontsize=9)
        return fig

    return Figure(["value", *cols], rows, draw)


def sweep_outlet(st: Study, fits: dict, key: str) -> Figure | None:
    """v_o / v_o(0) against x_bar for each value (does the collapse of Fig. 4 hold?); the s.e. propagates v_o's
    and v_o(0)'s as independent."""
    ds = _sweep_of(st, key)
    if ds is None or "v_o" not in ds:
        return None
    x, labels = _sweep_x(ds)
    xb = ds["x_bar"].values.astype(float)
    centre = int(np.argmin(np.abs(xb)))
    rows = []
    for i, v in enumerate(x):
        vo = ds["v_o"].isel({key: i}).values.astype(float)
        se = ds["v_o_se"].isel({key: i}).values.astype(float)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = vo / vo[centre]
            s_se = np.abs(s) * np.hypot(se / vo, se[centre] / vo[centre])
        rows += np.column_stack([np.full(len(xb), v), xb, s, s_se, vo, se]).tolist()
    name = dict(zip(x.tolist(), labels))

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(5.0, 3.8))
        if not per_value(ax, d, "value", x.tolist(), "x_bar", "v_o_scaled", "v_o_scaled_se",
                         label=lambda v: f"{key} = {name[v]}", ms=3.5, lw=1.2):
            _no_data(ax)
        ax.set_xlabel(XBAR)
        ax.set_ylabel(r"$v_o / v_o(0)$")
        ax.set_title(f"scaled outlet profile, {_sweep_title(ds)}", fontsize=9)
        ax.legend(fontsize=7.5)
        return fig

    return Figure(["value", "x_bar", "v_o_scaled", "v_o_scaled_se", "v_o", "v_o_se"], rows, draw)


def sweep_centreline(st: Study, fits: dict, key: str) -> Figure | None:
    """(a) v(y) and (b) I(y) on the centreline x = 0 for each value, y <= CENTRELINE_TOP, +- s.e."""
    ds = _sweep_of(st, key)
    if ds is None or "centreline_v" not in ds:
        return None
    x, labels = _sweep_x(ds)
    y = ds["y"].values.astype(float)
    cols = ["centreline_v", "centreline_v_se", "centreline_I", "centreline_I_se"]
    rows = []
    for i, v in enumerate(x):
        one = np.column_stack([np.full(len(y), v), y, *(ds[c].isel({key: i}).values.astype(float) for c in cols)])
        keep = (y <= CENTRELINE_TOP) & (np.isfinite(one[:, 2]) | np.isfinite(one[:, 4]))
        rows += one[keep].tolist()
    name = dict(zip(x.tolist(), labels))

    def draw(plt, d):
        fig, (a, b) = plt.subplots(1, 2, figsize=(8.4, 3.8))
        lab = lambda v: f"{key} = {name[v]}"  # noqa: E731
        if not per_value(a, d, "value", x.tolist(), "y", "v", "v_se", label=lab, ms=3, lw=1.1):
            _no_data(a)
        if not per_value(b, d, "value", x.tolist(), "y", "I", "I_se", label=lab, ms=3, lw=1.1, logy=True):
            _no_data(b)
        a.set_xlabel(TEX["y"])
        a.set_ylabel(r"$v$ at $x = 0$")
        a.set_title("(a) centreline speed", fontsize=9)
        b.set_yscale("log")
        b.set_xlabel(TEX["y"])
        b.set_ylabel(r"$I$ at $x = 0$")
        b.set_title("(b) centreline inertial number", fontsize=9)
        a.legend(fontsize=7.5)
        fig.suptitle(f"centreline, {_sweep_title(ds)}", fontsize=9.5)
        return fig

    return Figure(["value", "y", "v", "v_se", "I", "I_se"], rows, draw)


# ---------------------------------------------------------------- the declarations: one per figure


@dataclass(frozen=True)
class Declared:
    """One figure, declared once. name: its files DIR/figures/<name>.csv, .png and .pdf, and its --only
    choice; caption: its caption in report.html; make(st, fits): its Figure, or None when the study lacks the
    tables it draws. family: the PerSweep it was expanded from (else its own name)."""

    name: str
    caption: str
    make: Callable[[Study, dict], Figure | None]
    family: str = ""

    def file(self, out_dir: Path, ext: str) -> Path:
        return out_dir / f"{self.name}.{ext}"

    def expand(self, st: Study) -> list[Declared]:
        return [self]

    def listing(self) -> tuple[str, str]:
        return self.name, self.caption


@dataclass(frozen=True)
class PerSweep:
    """A family of figures, one per sweep that sweeps(st) lists (e.g. the study's sweeps over a config key, each
    by a name safe in a file name): sweep s's figure is Declared(f"{name}_{s}", caption.format(sweep=s),
    make(st, fits, s)). --only takes the family's name: every sweep's figure."""

    name: str
    caption: str
    make: Callable[[Study, dict, str], Figure | None]
    sweeps: Callable[[Study], list[str]]

    def expand(self, st: Study) -> list[Declared]:
        return [Declared(f"{self.name}_{s}", self.caption.format(sweep=s),
                         lambda st_, fits, s=s: self.make(st_, fits, s), family=self.name) for s in self.sweeps(st)]

    def listing(self) -> tuple[str, str]:
        return f"{self.name}_<sweep>", self.caption


# In report.html's order. Adding a figure: its function above, one line here (docs/ANALYSIS.md, "Figures").
FIGURES: list[Declared | PerSweep] = [
    Declared("fig1", "Fig. 1: snapshot of the base case's first member (reinserted grains green).", fig1),
    Declared("fig2", "Fig. 2: outlet velocity profiles v_o(x̄) for each fill height H.", fig2),
    Declared("fig3", "Fig. 3: (a) |v| with streamlines, (b) inertial number I, base case, y ≤ 50.", fig3),
    Declared("fig3_v_error", "Beside Fig. 3: (a) the mean |v|, (b) its relative standard error over the members "
             "v_se/|v| (fields.h5's fields_se), base case, y ≤ 50.", fig3_v_error),
    Declared("fig4", "Fig. 4: v_o(x̄) with the fitted self-similar profile, and v̄_o(x̄) = v_o/√(gD), each D.", fig4),
    Declared("fig5", "Fig. 5: v̄(y) at x̄ = 0 for each D, inset y ≤ 5.", fig5),
    Declared("fig6", "Fig. 6: I(x̄) in the central domain at several heights.", fig6),
    Declared("fig7", "Fig. 7: h_e and v_e (± s.e. over members) for I = 0.0015, 0.1, 0.3.",
             equi_figure(MAIN_I, "h_e", "h_e_se", "v_e", "v_e_se")),
    Declared("fig8", "Fig. 8: v̂_e = v_e/√(g h_e) and v̄_e = v_e/√(gD) (± s.e. over members).",
             equi_figure(MAIN_I, "v_hat_e", "v_hat_e_se", "v_bar_e", "v_bar_e_se")),
    Declared("fig9", "Fig. 9: v̂_r(x̄) with v̄_r insets (± s.e. over members).", fig9),
    Declared("fig10", "Fig. 10: v̂_r at x̄ = 0 against I.", fig10),
    Declared("figS1", "Fig. S1: v̂_r and v̄_r for I = 0.0025, 0.005, 0.01.",
             equi_figure(S1_I, "v_hat_r", None, "v_bar_r")),
    Declared("figS2", "Fig. S2: v̂_r and v̄_r for I = 0.05, 0.15, 0.2, 0.25.",
             equi_figure(S2_I, "v_hat_r", None, "v_bar_r")),
    Declared("fig_beverloo", "Discharge rate W(D) ± s.e. with the weighted 2-D Beverloo fit.", fig_beverloo),
    Declared("fig_mu_I", "Stress ratio μ = τ/P against I, every trusted bin of the D sweep.", fig_mu_i),
    Declared("fig_avalanche_sizes", "Avalanche size distribution P(S ≥ s) per D, log-linear axes (clogging "
             "studies: the members' avalanches pooled).", fig_avalanche_sizes),
    Declared("fig_mean_avalanche", "Mean avalanche size ⟨s⟩ ± s.e. against D, log axis (clogging studies).",
             fig_mean_avalanche),
    Declared("fig_avalanche_law", "⟨s⟩ ± s.e. against D (the censored mean: open avalanches counted) with an "
             "exponential in D, in D² and a power law (D_c − D)^−γ fitted, AIC saying which the data prefer "
             "(clogging studies; fits.json's avalanche_laws).", fig_avalanche_law),
    Declared("fig_avalanche_collapse", "P(S ≥ x) against x/⟨s⟩ for every D on one plot: an exponential law "
             "collapses onto e^(−x/⟨s⟩) (clogging studies).", fig_avalanche_collapse),
    PerSweep("sweep_rate", "Discharge rate ± s.e. against {sweep}, the study's sweep of that key around its base "
             "case.", sweep_rate, _sweep_keys),
    PerSweep("sweep_outlet", "Scaled outlet profile v_o/v_o(0) against x̄ for each value of {sweep} (does the "
             "collapse of Fig. 4 hold?).", sweep_outlet, _sweep_keys),
    PerSweep("sweep_centreline", "Centreline v(y) and I(y) at x = 0 for each value of {sweep}.", sweep_centreline,
             _sweep_keys),
]
NAMES = [f.name for f in FIGURES]  # the declarations' names: --only's choices


def figures_of(st: Study) -> list[Declared]:
    """The study's figures in FIGURES's order, each PerSweep expanded over the study's sweeps."""
    return [f for decl in FIGURES for f in decl.expand(st)]


# ---------------------------------------------------------------- driver


def _pyplot():
    """matplotlib.pyplot on the Agg backend, or (None, why)."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as e:
        return None, f"matplotlib is not importable ({e}); on Debian: apt-get install python3-matplotlib"
    return plt, ""


def load_quietly(study_dir: os.PathLike | str) -> Study:
    """load_study without its warning for cases not merged yet (the callers report Study.skipped)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_study(study_dir)


def render(study_dir: os.PathLike | str, only: list[str] | None = None, log=None, study: Study | None = None) -> dict:
    """Writes DIR/figures/: every figure's CSV, PNG and PDF (only: just the figures, or families, of these
    names), and fits.json. Returns {"csv": [...], "png": [...], "pdf": [...], "skipped": [...], "missing": ""
    or why nothing was drawn}. study: DIR already loaded. Raises SilodemDataError for a folder it cannot read."""
    log = log or sys.stderr
    st = study or load_quietly(study_dir)
    if st.skipped:
        print(f"figures: cases not merged yet, left out: {', '.join(st.skipped)}", file=log)
    out_dir = Path(study_dir) / "figures"
    out_dir.mkdir(parents=True, exist_ok=True)
    result = {"csv": [], "png": [], "pdf": [], "skipped": [], "missing": ""}
    try:
        from .fits import study_fits

        fits = study_fits(st)
        write_atomic(out_dir / "fits.json", json.dumps(fits, indent=2, allow_nan=False) + "\n")
        result["fits"] = str(out_dir / "fits.json")
    except ImportError as e:
        fits = {}
        result["missing"] = f"scipy is not importable ({e}); on Debian: apt-get install python3-scipy. "
        print(f"figures: no fits.json: {result['missing']}", file=log)
    figs = []
    for decl in figures_of(st):
        if only and decl.name not in only and decl.family not in only:
            continue
        f = decl.make(st, fits)
        if f is None:
            print(f"figures: {decl.name} skipped (its tables are missing in {study_dir})", file=log)
            result["skipped"].append(decl.name)
            continue
        write_atomic(decl.file(out_dir, "csv"), f.csv())
        result["csv"].append(str(decl.file(out_dir, "csv")))
        figs.append((decl, f))
    plt, why = _pyplot()
    if plt is None:
        result["missing"] += why
        print(f"figures: {why}: wrote only the CSVs (and fits.json) in {out_dir}", file=log)
        return result
    _style(plt)
    for decl, f in figs:
        fig = f.draw(plt, f.data())
        for ext in ("png", "pdf"):
            target = decl.file(out_dir, ext)
            write_atomic(target, lambda out: fig.savefig(out, dpi=DPI, format=ext))
            fig.set_layout_engine("none")  # the PDF keeps the PNG's layout (same size in inches): half the work
            result[ext].append(str(target))
        plt.close(fig)
    return result


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.figures",
                                description="Draw the paper's figures (and Beverloo, mu(I)) of a silodem study "
                                            "folder into DIR/figures/: figX.png, figX.pdf, figX.csv, fits.json.")
    p.add_argument("dir", help="study folder (from `silodem study`): D<D>-H<H>/merged/ case folders and study.json")
    p.add_argument("--only", action="append", choices=NAMES, help="draw only this figure (repeatable)")
    a = p.parse_args(argv)
    try:
        r = render(a.dir, a.only)
    except SilodemDataError as e:
        print(f"figures: {e}", file=sys.stderr)
        return 2
    except OutputWriteError as e:
        print(f"figures: {e}", file=sys.stderr)
        return 1
    if r["missing"] and not r["png"]:
        return 1
    print(f"figures: {len(r['png'])} PNGs (and PDFs) in {Path(a.dir) / 'figures'}")
    return 0


__doc__ += "\n" + "".join(f"  {name:<14} {caption}\n" for name, caption in (f.listing() for f in FIGURES))

if __name__ == "__main__":
    sys.exit(main())
