# Owns: the figures of a study's sweeps (one set per swept key): the discharge rate against the value, the scaled
# outlet profile and the centreline v(y), I(y) per value; each as CSV, PNG and PDF. Not here: loading (sweeps.py).
"""Figures of a study's [study.sweeps]: `python3 -m silodem.sweep_figures DIR` writes, for each swept key K, into
DIR/figures/ (the key's dots kept: sweep_contact.mu_p_rate.png):

  sweep_<K>_rate        discharge rate (grains per unit time) against the value of K, mean +- s.e. over members
  sweep_<K>_outlet      v_o / v_o(0) against x_bar, one curve per value (does the collapse of the paper's Fig. 4 hold?)
  sweep_<K>_centreline  (a) v(y) and (b) I(y) on the centreline x = 0, one curve per value

each as .csv (the points drawn, long form, s.e. columns beside), .png and .pdf. A figure function takes the
sweep's Dataset (silodem.load_sweep) and returns a SweepFigure; render(DIR) draws every sweep of the study.
The value column of a CSV is the value's label (0.1, true, drop), as in the case folder's name.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from .errors import SilodemDataError
from .sweeps import load_sweep, sweep_keys

DPI = 150
CENTRELINE_TOP = 60.0  # [d] the y range of the centreline panels (the paper's Fig. 5)


@dataclass
class SweepFigure:
    """One figure: its CSV (header, rows of labels and numbers) and how to draw it."""

    name: str
    columns: list[str]
    rows: list[list]
    draw: Callable  # draw(plt) -> matplotlib Figure

    def csv(self) -> str:
        def cell(v) -> str:
            if isinstance(v, str):
                return v
            v = float(v)
            return "%.10g" % v if math.isfinite(v) else "NaN"

        return "\n".join([",".join(self.columns)] + [",".join(cell(v) for v in r) for r in self.rows]) + "\n"


def _numeric(ds: xr.Dataset) -> bool:
    return ds[ds.attrs["key"]].dtype.kind in "fiu"


def _values(ds: xr.Dataset) -> tuple[np.ndarray, list[str]]:
    """x positions of the values (the values, or 0, 1, ... for true/false and strings) and their labels."""
    key = ds.attrs["key"]
    labels = [str(v) for v in ds["label"].values]
    x = ds[key].values.astype(float) if _numeric(ds) else np.arange(len(labels), dtype=float)
    return x, labels


def _colours(n: int):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(v) for v in (np.linspace(0.0, 0.88, n) if n > 1 else [0.35])]


def _curve(ax, x, y, err, colour, label, marker="o"):
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return False
    ax.plot(x[ok], y[ok], "-", color=colour, marker=marker, ms=3.5, lw=1.2, label=label, mec="white", mew=0.4)
    if err is not None:
        good = ok & np.isfinite(err) & (err > 0)
        if good.any():
            ax.errorbar(x[good], y[good], yerr=err[good], fmt="none", ecolor=colour, elinewidth=0.9, capsize=2)
    return True


def _title_key(ds: xr.Dataset) -> str:
    """"contact.mu_p (base case D14-H50: 0.4)", or the key alone when the base is unknown (no study.json)."""
    base = ds.attrs.get("base")
    if base is None:
        return ds.attrs["key"]
    shown = f"{base:g}" if isinstance(base, float) else str(base).lower() if isinstance(base, bool) else str(base)
    return f"{ds.attrs['key']} (base case {ds.attrs.get('base_case')}: {shown})"


def rate_figure(ds: xr.Dataset) -> SweepFigure:
    """The discharge rate (grains per unit time) against the swept value, mean +- s.e. over members."""
    key = ds.attrs["key"]
    x, labels = _values(ds)
    rate = ds["discharge_rate"].values.astype(float)
    se = ds["discharge_rate_se"].values.astype(float)
    mass = ds["discharge_mass_rate"].values.astype(float)
    mass_se = ds["discharge_mass_rate_se"].values.astype(float)
    members = ds["members"].values.astype(float)
    rows = [[labels[i], x[i], rate[i], se[i], mass[i], mass_se[i], members[i]] for i in range(len(labels))]

    def draw(plt):
        fig, ax = plt.subplots(figsize=(4.8, 3.6))
        _curve(ax, x, rate, se, "tab:blue", None)
        if not _numeric(ds):
            ax.set_xticks(x, labels)
        ax.set_xlabel(key)
        ax.set_ylabel("discharge rate [grains per $\\sqrt{d/g}$]")
        ax.set_title(f"rate against {_title_key(ds)}", fontsize=9)
        ax.grid(True, color="0.9")
        return fig

    return SweepFigure(f"sweep_{key}_rate", ["value", "x", "discharge_rate", "discharge_rate_se", "discharge_mass_rate",
                                             "discharge_mass_rate_se", "members"], rows, draw)


def outlet_figure(ds: xr.Dataset) -> SweepFigure:
    """v_o / v_o(0) against x_bar per value; the s.e. propagates both v_o's and v_o(0)'s (independent) errors."""
    key = ds.attrs["key"]
    _, labels = _values(ds)
    xb = ds["x_bar"].values.astype(float)
    centre = int(np.argmin(np.abs(xb)))
    rows, curves = [], []
    for i, lab in enumerate(labels):
        v = ds["v_o"].isel({key: i}).values.astype(float)
        e = ds["v_o_se"].isel({key: i}).values.astype(float)
        v0, e0 = v[centre], e[centre]
        s = v / v0
        s_se = np.abs(s) * np.sqrt((e / v) ** 2 + (e0 / v0) ** 2)
        curves.append((lab, s, s_se))
        rows += [[lab, xb[j], s[j], s_se[j], v[j], e[j]] for j in range(len(xb))]

    def draw(plt):
        fig, ax = plt.subplots(figsize=(5.0, 3.8))
        for (lab, s, s_se), col in zip(curves, _colours(len(curves))):
            _curve(ax, xb, s, s_se, col, f"{key} = {lab}")
        ax.set_xlabel(r"$\bar{x} = 2x/D$")
        ax.set_ylabel(r"$v_o / v_o(0)$")
        ax.set_title(f"scaled outlet profile, {_title_key(ds)}", fontsize=9)
        ax.legend(fontsize=7.5)
        ax.grid(True, color="0.9")
        return fig

    return SweepFigure(f"sweep_{key}_outlet", ["value", "x_bar", "v_o_scaled", "v_o_scaled_se", "v_o", "v_o_se"], rows,
                       draw)


def centreline_figure(ds: xr.Dataset) -> SweepFigure:
    """(a) v(y) and (b) I(y) on the centreline x = 0, per value, y <= CENTRELINE_TOP, +- s.e."""
    key = ds.attrs["key"]
    _, labels = _values(ds)
    y = ds["y"].values.astype(float)
    keep = y <= CENTRELINE_TOP
    rows, curves = [], []
    for i, lab in enumerate(labels):
        one = ds.isel({key: i})
        v, v_se = (one[n].values.astype(float) for n in ("centreline_v", "centreline_v_se"))
        I, I_se = (one[n].values.astype(float) for n in ("centreline_I", "centreline_I_se"))
        curves.append((lab, v, v_se, I, I_se))
        shown = np.flatnonzero(keep & (np.isfinite(v) | np.isfinite(I)))
        rows += [[lab, y[j], v[j], v_se[j], I[j], I_se[j]] for j in shown]

    def draw(plt):
        fig, (a, b) = plt.subplots(1, 2, figsize=(8.4, 3.8))
        for (lab, v, v_se, I, I_se), col in zip(curves, _colours(len(curves))):
            _curve(a, y[keep], v[keep], v_se[keep], col, f"{key} = {lab}")
            pos = keep & (I > 0)
            _curve(b, y[pos], I[pos], I_se[pos], col, f"{key} = {lab}")
        a.set_xlabel(r"$y$ [$d$]")
        a.set_ylabel(r"$v$ [$\sqrt{gd}$] at $x = 0$")
        a.set_title("(a) centreline speed", fontsize=9)
        b.set_yscale("log")
        b.set_xlabel(r"$y$ [$d$]")
        b.set_ylabel(r"$I$ at $x = 0$")
        b.set_title("(b) centreline inertial number", fontsize=9)
        fig.suptitle(f"centreline x = 0, {_title_key(ds)}", fontsize=9.5)
        a.legend(fontsize=7.5)
        for ax in (a, b):
            ax.grid(True, color="0.9")
        return fig

    return SweepFigure(f"sweep_{key}_centreline", ["value", "y", "v", "v_se", "I", "I_se"], rows, draw)


FIGURES = (rate_figure, outlet_figure, centreline_figure)


def sweep_figures(study_dir: os.PathLike | str) -> list[SweepFigure]:
    """Every figure of every sweep of a study folder ([] for a study without sweeps)."""
    import warnings

    out = []
    for key in sweep_keys(study_dir):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # values not merged yet are left out (ds.attrs["skipped"])
            ds = load_sweep(study_dir, key)
        out += [make(ds) for make in FIGURES]
    return out


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f"{path.name}.tmp.{os.getpid()}")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def render(study_dir: os.PathLike | str) -> dict:
    """Writes every sweep figure's CSV, PNG and PDF into DIR/figures/. Returns {"csv": [...], "png": [...], "pdf":
    [...], "missing": "" or why nothing was drawn}. Raises SilodemDataError for a folder it cannot read."""
    out_dir = Path(study_dir) / "figures"
    figs = sweep_figures(study_dir)
    result = {"csv": [], "png": [], "pdf": [], "missing": ""}
    if not figs:
        return result
    out_dir.mkdir(parents=True, exist_ok=True)
    for f in figs:
        _write_atomic(out_dir / f"{f.name}.csv", f.csv())
        result["csv"].append(str(out_dir / f"{f.name}.csv"))
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as e:
        result["missing"] = f"matplotlib is not importable ({e}); on Debian: apt-get install python3-matplotlib"
        return result
    plt.rcParams.update({"font.size": 9, "figure.dpi": DPI, "figure.constrained_layout.use": True})
    for f in figs:
        fig = f.draw(plt)
        for ext in ("png", "pdf"):
            target = out_dir / f"{f.name}.{ext}"
            tmp = target.with_name(f"{target.name}.tmp.{os.getpid()}.{ext}")
            fig.savefig(tmp, dpi=DPI, format=ext)
            os.replace(tmp, target)
            result[ext].append(str(target))
        plt.close(fig)
    return result


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.sweep_figures",
                                description="Draw the figures of a silodem study's sweeps into DIR/figures/.")
    p.add_argument("dir", help="study folder (from `silodem study` with [study.sweeps])")
    a = p.parse_args(argv)
    try:
        r = render(a.dir)
    except SilodemDataError as e:
        print(f"sweep_figures: {e}", file=sys.stderr)
        return 2
    if r["missing"]:
        print(f"sweep_figures: {r['missing']}: wrote only the CSVs", file=sys.stderr)
        return 1
    print(f"sweep_figures: {len(r['png'])} PNGs (and PDFs) in {Path(a.dir) / 'figures'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
