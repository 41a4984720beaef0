#!/usr/bin/python3
# Owns: the hopper sweep's figure: the mean speed |v| of each ensemble's merged fields.h5 side by side (one panel
# per silo.hopper_angle, walls drawn, masked bins blank), titled with the discharge rate +- s.e. over its members;
# on stdout a CSV of those and of the stagnant fraction. Not here: running the ensembles (bench/hopper_sweep.sh),
# the package's figures (python/silodem/figures.py).
"""usage: hopper_v_fields.py OUT.png ENSEMBLE_DIR [ENSEMBLE_DIR ...]

Each ENSEMBLE_DIR is a `silodem ensemble --out` folder (its merged/ is loaded with silodem.data.load_run).
Run from the repository root with PYTHONPATH=python, e.g.
    PYTHONPATH=python /usr/bin/python3 bench/hopper_v_fields.py docs/figures/fig_hopper_v.png /tmp/hop/a0 /tmp/hop/a30 ...
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from silodem.data import load_run  # noqa: E402

# [sqrt(g d)] speed below which a bin counts as stagnant (measured at D = 10, H = 50: the flowing bins move at
# 0.2-5, the flat base's corners creep at 2e-4-0.05), and the heights [d] over which the stagnant fraction and the
# slowest bin are taken (the lower 30 d, below the free surface's fast layer)
STAGNANT_SPEED = 0.1
LOWER_PART = (0.0, 30.0)


def rate_and_se(run) -> tuple[float, float, int]:
    r = np.asarray(run.members["discharge_rate"]) if run.members is not None else np.array([])
    r = r[np.isfinite(r)]
    if r.size == 0:
        return math.nan, math.nan, 0
    se = float(np.std(r, ddof=1) / math.sqrt(r.size)) if r.size > 1 else math.nan
    return float(np.mean(r)), se, int(r.size)


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, dirs = Path(argv[1]), [Path(a) for a in argv[2:]]
    runs = [load_run(d / "merged") for d in dirs]
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 5.2), sharey=True, squeeze=False)
    vmax = max(float(np.nanmax(r.fields["v"])) for r in runs)
    print("angle_deg,discharge_rate,se,members,stagnant_fraction,min_speed")
    for ax, run in zip(axes[0], runs):
        silo = run.config.get("silo", {})
        W = float(silo.get("width", 40.0))
        D = float(silo.get("orifice_width", 14.0))
        angle = float(silo.get("hopper_angle", 0.0))
        v = run.fields["v"]
        mesh = ax.pcolormesh(v["x"], v["y"], v.values, shading="nearest", cmap="viridis",
                             norm=matplotlib.colors.LogNorm(vmin=1e-3, vmax=vmax))
        h = 0.5 * (W - D) * math.tan(math.radians(angle))
        top = float(v["y"].max())
        ax.plot([-W / 2, -W / 2, -D / 2], [top, h, 0.0], "k-", lw=1.5)
        ax.plot([W / 2, W / 2, D / 2], [top, h, 0.0], "k-", lw=1.5)
        rate, se, n = rate_and_se(run)
        yy = v["y"].values[:, None]
        finite = v.values[np.isfinite(v.values) & (yy >= LOWER_PART[0]) & (yy <= LOWER_PART[1])]
        stagnant = float(np.mean(finite < STAGNANT_SPEED)) if finite.size else math.nan
        slowest = float(finite.min()) if finite.size else math.nan
        print(f"{angle:g},{rate:.4g},{se:.2g},{n},{stagnant:.3f},{slowest:.2g}")
        ax.set_title(f"{angle:g}°: Q = {rate:.3g} ± {se:.2g}\n({n} members)", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x [d]")
    axes[0][0].set_ylabel("y [d]")
    fig.colorbar(mesh, ax=axes[0].tolist(), label="|v| [sqrt(g d)]", shrink=0.8)
    fig.suptitle(f"wedge hoppers, W = {W:g}, D = {D:g}: mean speed (log scale; blank: below the walls or "
                 f"too few samples)", fontsize=9)
    fig.savefig(out, dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
