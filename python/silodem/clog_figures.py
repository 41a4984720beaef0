# Owns: `python3 -m silodem.clog_figures DIR`, a thin command drawing only the clogging figures of a study.
# Not here: the figures themselves (figures/clogging.py, declared in figures/__init__.py's FIGURES), the command
# line's parsing and exit status (figures.command).
"""The clogging figures of a study folder (configs/clogging.toml): `python3 -m silodem.clog_figures DIR`.

The same as `python3 -m silodem.figures DIR --only fig_avalanche_sizes --only fig_mean_avalanche --only
fig_avalanche_law --only fig_avalanche_collapse` (and `silodem figures` / `silodem report` draw them too, for any
study whose cases pooled avalanches): DIR/figures/<name>.csv, .png and .pdf, and fits.json (its avalanche_laws).
Exit status 2 for a folder that is not a study or has no case with merged/avalanches.csv, 1 when matplotlib is
missing (the CSVs are written all the same).
"""

from __future__ import annotations

import sys
from pathlib import Path

from . import figures
from .errors import SilodemDataError

FIGURES = ("fig_avalanche_sizes", "fig_mean_avalanche", "fig_avalanche_law", "fig_avalanche_collapse")


def render(study_dir, log=None) -> dict:
    """figures.render of the clogging figures only; raises SilodemDataError when the study has no avalanches."""
    r = figures.render(study_dir, list(FIGURES), log=log)
    if not r["csv"]:
        raise SilodemDataError(Path(study_dir), "no case has merged/avalanches.csv (was the study run with "
                                                "clog.enabled?)")
    return r


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.clog_figures",
                                description="Draw a clogging study's figures into DIR/figures/.")
    p.add_argument("dir", help="study folder of configs/clogging.toml (study.json, D<D>-H<H>/merged/)")
    return figures.command(argv, p, lambda a: render(a.dir))


if __name__ == "__main__":
    sys.exit(main())
