# Owns: the figures of a study's sweeps over other config keys ([study.sweeps]): the discharge rate, the scaled
# outlet profile and the centreline against the swept value. Not here: loading a sweep (silodem.sweeps).
"""One figure of each family per sweep (figures/__init__.py's PerSweep declarations)."""

from __future__ import annotations

import numpy as np

from ..data import Study
from ..errors import MissingFileError
from ..sweeps import load_sweep, sweep_keys
from .kit import CENTRELINE_TOP, TEX, XBAR, Figure, _no_data, _series, per_value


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

