# Owns: the figure of a chains study (docs/ANALYSIS.md "Chains"): are its blocks independent samples? The lag-1
# autocorrelation of the base case's block means of |v| and I in every bin, the bins above 2 / sqrt(n) marked.
# Not here: the autocorrelation itself (src/analysis/block_autocorrelation.cpp: merged/tables/block_autocorrelation.csv).
"""fig_block_autocorrelation: a chains study's base case, r1 of v and of I per bin (None for a study of members)."""

from __future__ import annotations

import numpy as np

from ..data import Study
from .kit import Figure, _no_data
from .maps import _base_lines, _map_axes, _map_planes

TABLE = "block_autocorrelation"  # merged/tables/block_autocorrelation.csv: x, y, v, I (r1 per bin)


def fig_block_autocorrelation(st: Study, fits: dict) -> Figure | None:
    """Two maps of the base case: r1 of the block means of |v| (a) and of I (b), from -1 to 1, each bin above
    the threshold 2 / sqrt(n) (merged/summary.json's block_autocorrelation) outlined. CSV: x, y, v, I (r1),
    v_beyond, I_beyond (1 where above the threshold)."""
    base = st.base()
    t = base.table(TABLE) if base is not None else None
    info = base.merged.summary.get("block_autocorrelation") if base is not None else None
    if t is None or not isinstance(info, dict):
        return None
    thr = float(info["threshold"])
    with np.errstate(invalid="ignore"):
        vb = np.where(np.isfinite(t["v"]), (t["v"] > thr).astype(float), np.nan)
        ib = np.where(np.isfinite(t["I"]), (t["I"] > thr).astype(float), np.nan)
    rows = np.column_stack([t["x"], t["y"], t["v"], t["I"], vb, ib]).tolist()
    n, chains, D = int(info["blocks"]), int(info["chains"]), base.D

    def draw(plt, d):
        fig, a, b, grid = _map_axes(plt, d, rf"(a) $r_1$ of $|\mathbf{{v}}|$, {base.name}",
                                    rf"(b) $r_1$ of $I$ ({n} blocks, {chains} chains; outlined: "
                                    rf"$r_1 > 2/\sqrt{{n}} = {thr:.2f}$)")
        if grid is None:
            return fig
        xe, ye, (R_v, R_i, B_v, B_i) = _map_planes(d, grid, (a, b), "v", "I", "v_beyond", "I_beyond")
        for ax, R, B in ((a, R_v, B_v), (b, R_i, B_i)):
            if not np.isfinite(R).any():
                _no_data(ax)
                continue
            m = ax.pcolormesh(xe, ye, np.ma.masked_invalid(R), cmap="RdBu_r", vmin=-1.0, vmax=1.0, shading="flat")
            fig.colorbar(m, cax=ax.inset_axes([1.03, 0.0, 0.045, 1.0]), label=r"$r_1$")
            xc, yc = 0.5 * (xe[:-1] + xe[1:]), 0.5 * (ye[:-1] + ye[1:])
            iy, ix = np.nonzero(np.nan_to_num(B) > 0)
            w = xe[1] - xe[0]
            for j, i in zip(iy, ix):
                ax.add_patch(plt.Rectangle((xc[i] - w / 2, yc[j] - w / 2), w, w, fill=False, lw=0.8,
                                           edgecolor="black"))
        _base_lines((a, b), xe, D)
        return fig

    return Figure(["x", "y", "v", "I", "v_beyond", "I_beyond"], rows, draw)
