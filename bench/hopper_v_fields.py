#!/usr/bin/env python3
# Owns: the hopper sweep's figure: the mean speed |v| of each ensemble's merged fields.h5 side by side (one panel
# per silo.hopper_angle, hopper walls drawn, masked bins blank), each titled with the discharge rate +- s.e. over
# its members, and the same numbers as a table on stdout. Not here: running the ensembles (bench/hopper_sweep.sh),
# the package's figures (python/silodem/figures.py).
"""usage: hopper_v_fields.py OUT.png ENSEMBLE_DIR [ENSEMBLE_DIR ...]

Each ENSEMBLE_DIR is a `silodem ensemble --out` folder (its merged/ is loaded with silodem.data.load_run).
Run from the repository root with PYTHONPATH=python, e.g.
    PYTHONPATH=python python3 bench/hopper_v_fields.py docs/figures/fig_hopper_v.png /tmp/hop/a0 /tmp/hop/a30 ...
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

# [sqrt(g d)] speed below which a bin counts as stagnant in the printed stagnant fraction (the flowing core moves
# at ~0.1-1; creep in a stagnant zone is ~1e-3)
STAGNANT_SPEED = 0.01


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
    print("angle_deg,discharge_rate,se,members,stagnant_fraction")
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
        finite = v.values[np.isfinite(v.values) & (v["y"].values[:, None] >= 0)]
        stagnant = float(np.mean(finite < STAGNANT_SPEED)) if finite.size else math.nan
        print(f"{angle:g},{rate:.4g},{se:.2g},{n},{stagnant:.3f}")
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
