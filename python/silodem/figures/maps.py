# Owns: the paper's pictures of the silo: Fig. 1 (a snapshot) and the Fig. 3 maps (|v| with streamlines, log I),
# and beside Fig. 3 the map of |v|'s relative standard error. Not here: the curves (paper.py), the kit (kit.py).
"""Fig. 1, Fig. 3 and fig3_v_error: the base case drawn as a picture of the silo."""

from __future__ import annotations

import math

import numpy as np

from ..data import Study, read_csv, read_toml
from ..errors import SilodemDataError
from .kit import TEX, Figure, _no_data

MAP_TOP = 50.0        # [d] Fig. 3 shows y up to 50, as the paper's caption says
I_QUASI_STATIC = 1e-3  # [1] da Cruz et al. 2005: quasi-static I <= 1e-3 < dense <= 0.1 < rapid
I_RAPID = 0.1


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

