# Owns: the figures of a study's sweeps over other config keys ([study.sweeps]): the discharge rate, the scaled
# outlet profile, the centreline, the stagnant zones' angle and (clogging) the mean avalanche size against the swept
# value. Not here: loading a sweep (silodem.sweeps), measuring the angle (silodem.stagnant).
"""One figure of each family per sweep (figures/__init__.py's PerSweep declarations)."""

from __future__ import annotations

import numpy as np

from ..data import Study, load_run
from ..errors import MissingFileError
from ..stagnant import STAGNANT_SPEED, stagnant_angles
from ..sweeps import load_sweep, sweep_keys
from .kit import CENTRELINE_TOP, TEX, XBAR, Figure, _no_data, _series, each_value, per_value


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



def _per_value(d: dict, column: str, values, where=None) -> np.ndarray:
    """d[column] of the first row of each value (and `where`), NaN for a value without such a row."""
    out = np.full(len(values), np.nan)
    for i, v in enumerate(values):
        m = np.flatnonzero((d["value"] == v) & (True if where is None else where))
        if m.size:
            out[i] = d[column][m[0]]
    return out


STAGNANT_COLUMNS = ["value", "side", "y", "x_b", "x_fit", "side_angle", "side_foot", "angle", "angle_se", "foot",
                    "foot_se", "members"]


def _stagnant_rows(v: float, a) -> list[list[float]]:
    """One value's CSV rows: a row per boundary point (side -1 left, +1 right), or one row of its means alone."""
    rows = []
    means = [a.angle, a.angle_se, a.foot, a.foot_se, a.members]
    for sign, side in ((-1, a.left), (1, a.right)):
        fit = side.intercept + side.slope * side.y
        rows += [[v, sign, yb, xb, xf, side.angle, side.foot, *means] for yb, xb, xf in zip(side.y, side.x, fit)]
    return rows or [[v, 0, np.nan, np.nan, np.nan, np.nan, np.nan, *means]]


def _mean_and_sides(ax, d: dict, vals, column: str, side_column: str) -> None:
    """The two sides' mean +- s.e. (d[column], d[column + "_se"]) and each side's value against the swept value."""
    if not _series(ax, vals, _per_value(d, column, vals), _per_value(d, column + "_se", vals), colour="k",
                   marker="o", label=r"mean of both sides $\pm$ s.e."):
        _no_data(ax)
    for sign, colour, marker, what in ((-1, "tab:blue", "<", "left"), (1, "tab:red", ">", "right")):
        ax.plot(vals, _per_value(d, side_column, vals, d["side"] == sign), marker=marker, ls="none", color=colour,
                ms=5, label=f"{what} side")
    ax.legend(fontsize=7)


def sweep_stagnant(st: Study, fits: dict, key: str) -> Figure | None:
    """The stagnant zones (silodem.stagnant: the boundary |v| = STAGNANT_SPEED of the merged field, a line fitted on
    each side) against the value: (a) the angle, (b) the foot (the line's |x| at the base), each the two sides' mean
    +- s.e. over the members' own fields and each side; (c) the boundary points and fitted lines of each value.
    CSV: one row per boundary point."""
    ds = _sweep_of(st, key)
    if ds is None:
        return None
    x, labels = _sweep_x(ds)
    rows = []
    for v, case in zip(x.tolist(), ds["case"].values):
        rows += _stagnant_rows(v, stagnant_angles(load_run(st.path / str(case) / "merged")))
    name = dict(zip(x.tolist(), labels))

    def draw(plt, d):
        fig, (a, b, c) = plt.subplots(1, 3, figsize=(12.6, 3.8))
        vals = np.unique(d["value"])
        _mean_and_sides(a, d, vals, "angle", "side_angle")
        _mean_and_sides(b, d, vals, "foot", "side_foot")
        for ax, what, title in ((a, "angle to the horizontal [deg]", f"(a) angle of the |v| = {STAGNANT_SPEED:g} "
                                 "boundary"), (b, r"foot: $|x|$ at $y = 0$ [d]", "(b) where it meets the base")):
            if labels and ds[key].dtype.kind not in "fiu":
                ax.set_xticks(x, labels)
            ax.set_xlabel(key)
            ax.set_ylabel(what)
            ax.set_title(title, fontsize=9)
        for v, colour, marker in each_value(vals.tolist()):
            for sign in (-1, 1):
                m = (d["value"] == v) & (d["side"] == sign)
                c.plot(d["x_b"][m], d["y"][m], marker=marker, ls="none", color=colour, ms=3.5,
                       label=f"{key} = {name.get(v, v)}" if sign < 0 else None)
                c.plot(d["x_fit"][m], d["y"][m], "-", color=colour, lw=1.0)
        c.set_xlabel(TEX["x"])
        c.set_ylabel(TEX["y"])
        c.set_title("(c) boundary points and fitted lines", fontsize=9)
        c.legend(fontsize=7)
        fig.suptitle(f"stagnant zones, {_sweep_title(ds)}", fontsize=9.5)
        return fig

    return Figure(STAGNANT_COLUMNS, rows, draw)


AVALANCHE_COLUMNS = ["value", "avalanches", "clogs", "mean_avalanche_size", "mean_avalanche_size_se",
                     "mean_avalanche_size_censored", "mean_avalanche_size_censored_se", "discharge_rate",
                     "discharge_rate_se", "members"]


def sweep_avalanche(st: Study, fits: dict, key: str) -> Figure | None:
    """The mean avalanche size <s> against the value (a clogging study: merged/summary.json's censored mean +- its
    s.e., and the complete avalanches' mean), log axis; None for a sweep without [clog]."""
    ds = _sweep_of(st, key)
    if ds is None or "avalanches" not in ds or not np.isfinite(ds["avalanches"].values.astype(float)).any():
        return None
    x, labels = _sweep_x(ds)
    rows = np.column_stack([x, *(ds[c].values.astype(float) for c in AVALANCHE_COLUMNS[1:])]).tolist()
    D = sorted({float(v) for v in ds["D"].values if np.isfinite(v)})

    def draw(plt, d):
        fig, ax = plt.subplots(figsize=(4.8, 3.6))
        drawn = _series(ax, d["value"], d["mean_avalanche_size_censored"], d["mean_avalanche_size_censored_se"],
                        colour="k", marker="o", label="censored mean (open avalanches counted)", logy=True)
        drawn |= _series(ax, d["value"], d["mean_avalanche_size"], d["mean_avalanche_size_se"], colour="tab:red",
                         marker="s", label="mean of the complete avalanches", logy=True, ls=":")
        if not drawn:
            _no_data(ax)
        if labels and ds[key].dtype.kind not in "fiu":
            ax.set_xticks(x, labels)
        ax.set_yscale("log")
        ax.set_xlabel(key)
        ax.set_ylabel(r"mean avalanche size $\langle s \rangle$ [grains]")
        ax.set_title(f"{', '.join(f'D = {v:g}' for v in D)}: {_sweep_title(ds)}", fontsize=8.5)
        ax.legend(fontsize=7)
        return fig

    return Figure(AVALANCHE_COLUMNS, rows, draw)
