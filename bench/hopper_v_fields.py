#!/usr/bin/python3
# Owns: drawing the hopper sweep's figure from `silodem ensemble` folders (what bench/hopper_sweep.sh runs): the
# package's fig_hopper_v into OUT.png, and fig_hopper_flow's numbers on stdout. Not here: the figures (the package's
# python/silodem/figures/hoppers.py; `silodem figures DIR` draws both for a study sweeping silo.hopper_angle).
"""usage: hopper_v_fields.py OUT.png ENSEMBLE_DIR [ENSEMBLE_DIR ...]

Each ENSEMBLE_DIR is a `silodem ensemble --out` folder (its merged/ is loaded with silodem.data.load_run).
Run from the repository root with PYTHONPATH=python, e.g.
    PYTHONPATH=python /usr/bin/python3 bench/hopper_v_fields.py docs/figures/fig_hopper_v.png /tmp/hop/a0 /tmp/hop/a30 ...
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from silodem.data import load_run  # noqa: E402
from silodem.figures.hoppers import hopper_flow, hopper_maps  # noqa: E402


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, dirs = Path(argv[1]), [Path(a) for a in argv[2:]]
    runs = [load_run(d / "merged") for d in dirs]
    print("angle_deg,discharge_rate,se,members,stagnant_fraction,min_speed")
    for angle, rate, se, n, stagnant, slowest in hopper_flow(runs).rows:
        print(f"{angle:g},{rate:.4g},{se:.2g},{n},{stagnant:.3f},{slowest:.2g}")
    maps = hopper_maps(runs)
    maps.draw(plt, maps.data()).savefig(out, dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
