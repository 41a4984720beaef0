# Owns: the wedge hoppers' figures (docs/ANALYSIS.md "Wedge hoppers"): the mean speed |v| of each silo.hopper_angle
# side by side, walls drawn, and funnel or mass flow (the stagnant fraction, the slowest bin) against the angle.
# Not here: the hopper walls and the masked bins (src/engine, src/analysis), running the sweep (bench/hopper_sweep.sh).
"""fig_hopper_v and fig_hopper_flow, of a study sweeping silo.hopper_angle (or whose base case is a hopper), and
of a list of runs (hopper_maps, hopper_flow: what bench/hopper_v_fields.py draws from ensemble folders)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..data import Run, Study, load_run
from ..stagnant import STAGNANT_SPEED
from ..sweeps import sweep_keys
from .kit import Figure
from .sweeps import _sweep_of

HOPPER_KEY = "silo.hopper_angle"
# The heights [d] over which the stagnant fraction (bins slower than silodem.stagnant's STAGNANT_SPEED) and the
# slowest bin are taken (the lower 30 d, below the free surface's fast layer)
LOWER_PART = (0.0, 30.0)
V_FLOOR = 1e-3  # [sqrt(g d)] the bottom of the log colour scale


@dataclass
class Hopper:
    """One run's panel: its silo (W, D, angle [deg]), its |v| field, the discharge rate +- s.e. over its members,
    and the flow's stagnant fraction and slowest bin over LOWER_PART."""

    W: float
    D: float
    angle: float
    v: object  # xarray.DataArray on (y, x)
    rate: float
    se: float
    members: int
    stagnant: float
    slowest: float


def rate_and_se(run: Run) -> tuple[float, float, int]:
    """The mean discharge rate over a merge's members, its standard error (NaN for one member) and the members."""
    r = np.asarray(run.members["discharge_rate"]) if run.members is not None else np.array([])
    r = r[np.isfinite(r)]
    if r.size == 0:
        return math.nan, math.nan, 0
    se = float(np.std(r, ddof=1) / math.sqrt(r.size)) if r.size > 1 else math.nan
    return float(np.mean(r)), se, int(r.size)


def hopper_of(run: Run) -> Hopper:
    silo = run.config.get("silo", {})
    v = run.fields["v"]
    yy = v["y"].values[:, None]
    lower = v.values[np.isfinite(v.values) & (yy >= LOWER_PART[0]) & (yy <= LOWER_PART[1])]
    return Hopper(float(silo.get("width", 40.0)), float(silo.get("orifice_width", 14.0)),
                  float(silo.get("hopper_angle", 0.0)), v, *rate_and_se(run),
                  float(np.mean(lower < STAGNANT_SPEED)) if lower.size else math.nan,
                  float(lower.min()) if lower.size else math.nan)


def hopper_maps(runs: list[Run]) -> Figure | None:
    """|v| of each run (merged/ folders) side by side, one panel per run; CSV: angle, x, y, v of every bin."""
    hs = [hopper_of(r) for r in runs]
    if not hs:
        return None
    rows = []
    for h in hs:
        x, y = np.meshgrid(h.v["x"].values, h.v["y"].values)
        rows += np.column_stack([np.full(x.size, h.angle), x.ravel(), y.ravel(), h.v.values.ravel()]).tolist()

    def draw(plt, d):
        import matplotlib

        fig, axes = plt.subplots(1, len(hs), figsize=(3.2 * len(hs), 5.2), sharey=True, squeeze=False)
        vmax = max(float(np.nanmax(h.v)) for h in hs)
        for ax, h in zip(axes[0], hs):
            mesh = ax.pcolormesh(h.v["x"], h.v["y"], h.v.values, shading="nearest", cmap="viridis",
                                 norm=matplotlib.colors.LogNorm(vmin=V_FLOOR, vmax=vmax))
            wall_top = 0.5 * (h.W - h.D) * math.tan(math.radians(h.angle))
            top = float(h.v["y"].max())
            ax.plot([-h.W / 2, -h.W / 2, -h.D / 2], [top, wall_top, 0.0], "k-", lw=1.5)
            ax.plot([h.W / 2, h.W / 2, h.D / 2], [top, wall_top, 0.0], "k-", lw=1.5)
            ax.set_title(f"{h.angle:g}°: Q = {h.rate:.3g} ± {h.se:.2g}\n({h.members} members)", fontsize=9)
            ax.set_aspect("equal")
            ax.set_xlabel("x [d]")
        axes[0][0].set_ylabel("y [d]")
        fig.colorbar(mesh, ax=axes[0].tolist(), label="|v| [sqrt(g d)]", shrink=0.8)
        fig.suptitle(f"wedge hoppers, W = {h.W:g}, D = {h.D:g}: mean speed (log scale; blank: below the walls or "
                     f"too few samples)", fontsize=9)
        return fig

    return Figure(["angle", "x", "y", "v"], rows, draw)


FLOW_COLUMNS = ["angle", "discharge_rate", "discharge_rate_se", "members", "stagnant_fraction", "min_speed"]


def hopper_flow(runs: list[Run]) -> Figure | None:
    """Funnel or mass flow against the angle: the stagnant fraction of the lower bins and the slowest bin's |v|."""
    hs = [hopper_of(r) for r in runs]
    if not hs:
        return None
    rows = [[h.angle, h.rate, h.se, h.members, h.stagnant, h.slowest] for h in hs]

    def draw(plt, d):
        fig, (a, b) = plt.subplots(1, 2, figsize=(8.0, 3.4))
        a.plot(d["angle"], d["stagnant_fraction"], "o-", color="tab:blue")
        a.set_ylabel(f"fraction of bins of y in [{LOWER_PART[0]:g}, {LOWER_PART[1]:g}] with |v| < {STAGNANT_SPEED:g}")
        ok = d["min_speed"] > 0
        b.semilogy(d["angle"][ok], d["min_speed"][ok], "s-", color="tab:red")
        b.set_ylabel("slowest bin |v| [sqrt(g d)]")
        for ax in (a, b):
            ax.set_xlabel("hopper angle [deg]")
        return fig

    return Figure(FLOW_COLUMNS, rows, draw)


def hopper_runs(st: Study) -> list[Run]:
    """The merged runs of the study's silo.hopper_angle sweep in angle order; without that sweep the base case's,
    if it is a hopper; else none."""
    if HOPPER_KEY in sweep_keys(st.path):
        ds = _sweep_of(st, HOPPER_KEY)
        return [] if ds is None else [load_run(st.path / str(c) / "merged") for c in ds["case"].values]
    base = st.base()
    if base is not None and float(base.merged.config.get("silo", {}).get("hopper_angle", 0.0)) > 0.0:
        return [base.merged]
    return []


def fig_hopper_v(st: Study, fits: dict) -> Figure | None:
    return hopper_maps(hopper_runs(st))


def fig_hopper_flow(st: Study, fits: dict) -> Figure | None:
    return hopper_flow(hopper_runs(st))
