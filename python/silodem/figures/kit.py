# Owns: what every figure family draws with: the paper's notation, a Figure (its CSV rows and how to draw them),
# a sweep's rows, the series/error-bar helpers, the colours and markers, the style, the atomic file write.
# Not here: the figures themselves (paper.py, maps.py, sweeps.py, clogging.py), the driver (__init__.py).
"""The kit of silodem's figures: Figure, sweep_rows, _series / per_value / each_value, labels, write_atomic."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Callable

import numpy as np

from ..data import Case
from ..errors import OutputWriteError

DPI = 150
MATCH_TOL = 1e-6      # [1] tolerance when a figure selects rows by I* or x_bar (values are decimal)
CENTRELINE_TOP = 60.0  # [d] Fig. 5's y range (and the sweeps' centreline figures')

# The paper's notation (mathtext).
XBAR = r"$\bar{x}$"
TEX = {"v_o": r"$v_o$", "v_bar_o": r"$\bar{v}_o$", "v_bar": r"$\bar{v}$", "h_e": r"$h_e$", "v_e": r"$v_e$",
       "v_hat_e": r"$\hat{v}_e$", "v_bar_e": r"$\bar{v}_e$", "v_hat_r": r"$\hat{v}_r$", "v_bar_r": r"$\bar{v}_r$",
       "I": r"$I$", "mu": r"$\mu = \tau/P$", "W": r"$W$", "D": r"$D$", "x": r"$x$", "y": r"$y$"}


def _g(v: float) -> str:
    return f"{v:g}"


def dlabel(D: float) -> str:
    return rf"$D = {_g(D)}$"


def hlabel(H: float) -> str:
    return rf"$H = {_g(H)}$"


def ilabel(i: float) -> str:
    return rf"$I = {_g(i)}$"


# ---------------------------------------------------------------- the CSVs


def _cell(v: float) -> str:
    """As `silodem figures` has always written them: 10 significant digits, NaN for a missing value."""
    v = float(v)
    return "%.10g" % v if math.isfinite(v) else "NaN"


def write_atomic(path: Path, content: str | bytes | Callable[[BinaryIO], None]) -> None:
    """Writes `content` (text, bytes, or a function that writes into the open binary file) to a temporary file
    beside `path`, fsyncs it and renames it over `path`: a reader sees the old file or the whole new one. A
    failed write (a full disk, an exception in the function) removes the temporary file and re-raises; an OSError
    as OutputWriteError naming `path`."""
    tmp = path.with_name(f"{path.name}.tmp.{os.getpid()}")
    try:
        with open(tmp, "w" if isinstance(content, str) else "wb") as f:
            if callable(content):
                content(f)
            else:
                f.write(content)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise OutputWriteError(path, e.strerror or str(e)) from e
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


@dataclass
class Figure:
    """What a figure's function makes: its CSV (columns, rows) and how to draw it from those rows. Its name and
    caption are in its declaration (FIGURES)."""

    columns: list[str]
    rows: list[list[float]]
    draw: Callable  # draw(plt, data) -> matplotlib Figure; data: {column: np.ndarray}

    def csv(self) -> str:
        lines = [",".join(self.columns)]
        lines += [",".join(_cell(v) for v in r) for r in self.rows]
        return "\n".join(lines) + "\n"

    def data(self) -> dict[str, np.ndarray]:
        a = np.asarray(self.rows, dtype=float).reshape(len(self.rows), len(self.columns))
        return {c: a[:, i] for i, c in enumerate(self.columns)}


# ---------------------------------------------------------------- a sweep's rows


@dataclass
class SweepRows:
    """A sweep's points in long form: columns (the swept quantity, then the table's columns), rows (each case's
    table rows, led by the case's value) and values (the value of every case that has the table, in sweep
    order: one series each)."""

    columns: list[str]
    rows: list[list[float]]
    values: list[float]


def _numbers(t, name: str) -> np.ndarray:
    return t[name].to_numpy(dtype=float)


def sweep_rows(cases: list[Case], key: str, table: str, columns, *, keep: Callable | None = None,
               optional=(), needs=(), value: Callable[[Case], float] | None = None) -> SweepRows:
    """merged/tables/<table>.csv of every case of a sweep, gathered: each kept row as [value, *columns].
    key names the swept quantity's column ("D", "H"); a case's value is getattr(case, key) unless `value` gives
    it (a sweep over another config key). keep(t): the mask of the table's rows to keep. A column of
    `optional` that a table lacks is NaN; a case without the table, or whose table lacks a column of `needs`,
    is left out."""
    value = value or (lambda c: getattr(c, key))
    rows, values = [], []
    for c in cases:
        t = c.table(table)
        if t is None or any(n not in t for n in needs):
            continue
        if keep is not None:
            with np.errstate(invalid="ignore"):
                t = t[keep(t)]
        v = value(c)
        values.append(v)
        cols = [np.full(len(t), np.nan) if n in optional and n not in t else _numbers(t, n) for n in columns]
        rows += [[v, *r] for r in np.column_stack(cols)]
    return SweepRows([key, *columns], rows, values)


# ---------------------------------------------------------------- drawing helpers


def _colours(n: int):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(v) for v in (np.linspace(0.0, 0.88, n) if n > 1 else [0.35])]


MARKERS = "osD^vP<>Xh"


def _no_data(ax) -> None:
    ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center", color="0.4", fontsize=12)


def _series(ax, x, y, err=None, *, colour, marker, label, logx=False, logy=False, ms=4.5, lw=1.3, ls="-"):
    """Line with markers, broken where y is NaN (no line across a gap); error bars where err is finite.
    Returns whether anything was drawn."""
    ok = np.isfinite(x) & np.isfinite(y)
    if logx:
        ok &= x > 0
    if logy:
        ok &= y > 0
    if not ok.any():
        return False
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    ok = ok[order]
    yy = np.where(ok, y, np.nan)
    ax.plot(x, yy, ls=ls, lw=lw, color=colour, marker=marker, ms=ms, label=label, mec="white", mew=0.4)
    if err is not None:
        e = err[order]
        good = ok & np.isfinite(e) & (e > 0)
        if good.any():
            ax.errorbar(x[good], y[good], yerr=e[good], fmt="none", ecolor=colour, elinewidth=1.0, capsize=2.5,
                        capthick=1.0, alpha=0.9)
    return True


def each_value(values) -> list[tuple[float, tuple, str]]:
    """(value, colour, marker) of each series of a sweep, in sweep order: where every figure's values get
    their colours and markers."""
    return [(v, c, MARKERS[i % len(MARKERS)]) for i, (v, c) in enumerate(zip(values, _colours(len(values))))]


def per_value(ax, d: dict, key: str, values, x: str, y: str, err: str | None = None, *, where=None,
              tol: float | None = None, label: Callable[[float], str] | None = None, **style) -> bool:
    """One series per value of column `key` (one per D, per H, per height): d[y] against d[x] (+- d[err]) over
    the rows with d[key] == value (within `tol` when given) and `where`, labelled label(value); style: _series's
    keywords. Returns whether any series drew a point."""
    drawn = False
    for v, colour, marker in each_value(values):
        m = np.abs(d[key] - v) < tol if tol is not None else d[key] == v
        if where is not None:
            m = m & where
        drawn |= _series(ax, d[x][m], d[y][m], d[err][m] if err else None, colour=colour, marker=marker,
                         label=label(v) if label else None, **style)
    return drawn


def _log_minor_labels(axis) -> None:
    """Labels on some minor ticks of a log axis that spans less than two decades (else one label or two)."""
    from matplotlib.ticker import LogFormatterSciNotation

    axis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(2, 0.5)))


def _style(plt) -> None:
    plt.rcParams.update({
        "font.size": 10, "axes.titlesize": 10.5, "axes.labelsize": 11, "legend.fontsize": 8.5,
        "axes.grid": True, "grid.color": "0.9", "grid.linewidth": 0.6, "axes.axisbelow": True,
        "mathtext.fontset": "dejavusans", "figure.dpi": DPI, "figure.constrained_layout.use": True,
        "legend.frameon": True, "legend.framealpha": 0.9, "legend.edgecolor": "0.8",
    })
