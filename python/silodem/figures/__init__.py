"""The study's figures in matplotlib: `python3 -m silodem.figures DIR` (what `silodem figures DIR` runs).

For each figure it writes DIR/figures/<name>.csv (the points drawn, in long form; the columns `silodem
figures` has always written), <name>.png and <name>.pdf, and DIR/figures/fits.json (silodem.fits: the 2-D
Beverloo law over the D sweep, the outlet profile per D, a clogging study's <s>(D) laws). Without matplotlib
it writes the CSVs and fits.json, says on stderr what is missing and exits with status 1; a folder it cannot
read exits with 2.

The package, by family: kit (what every figure draws with), maps (Figs. 1, 3 and fig3_v_error), paper (the paper's
curves, Beverloo, mu(I)), sweeps ([study.sweeps]), clogging (avalanches), hoppers (a silo.hopper_angle sweep),
chains (the blocks' autocorrelation); this module declares them, draws them and is the command line of figures and
clog_figures (command). Every name the families define is also importable from here (silodem.figures.fig3,
.sweep_rows).

Each figure is declared once, in FIGURES (its name, its caption in report.html, its function); the list
that ends this docstring is made from it.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..data import Case, Study, load_study  # noqa: F401
from ..errors import run_command
from .chains import fig_block_autocorrelation  # noqa: F401
from .clogging import (AVALANCHE_KEYS, fig_avalanche_collapse, fig_avalanche_law,  # noqa: F401
                       fig_avalanche_sizes, fig_mean_avalanche)
from .kit import (CENTRELINE_TOP, DPI, MARKERS, MATCH_TOL, TEX, XBAR, Figure, SweepRows, _cell,  # noqa: F401
                  _colours, _g, _log_minor_labels, _no_data, _numbers, _series, _style, dlabel, each_value,
                  hlabel, ilabel, per_value, sweep_rows, write_atomic)
from .hoppers import HOPPER_KEY, fig_hopper_flow, fig_hopper_v, hopper_flow, hopper_maps  # noqa: F401
from .maps import I_QUASI_STATIC, I_RAPID, MAP_TOP, fig1, fig3, fig3_v_error  # noqa: F401
from .paper import (EQUI_COLS, FIG6A_Y, FIG6B_Y, INSET_TOP, MAIN_I, S1_I, S2_I, equi_figure, fig2,  # noqa: F401
                    fig4, fig5, fig6, fig9, fig10, fig_beverloo, fig_mu_i)
from ..stagnant import STAGNANT_SPEED
from .sweeps import _sweep_keys, sweep_avalanche, sweep_centreline, sweep_outlet, sweep_rate, sweep_stagnant

# ---------------------------------------------------------------- the declarations: one per figure


@dataclass(frozen=True)
class Declared:
    """One figure, declared once. name: its files DIR/figures/<name>.csv, .png and .pdf, and its --only
    choice; caption: its caption in report.html; make(st, fits): its Figure, or None when the study lacks the
    tables it draws. family: the PerSweep it was expanded from (else its own name)."""

    name: str
    caption: str
    make: Callable[[Study, dict], Figure | None]
    family: str = ""

    def file(self, out_dir: Path, ext: str) -> Path:
        return out_dir / f"{self.name}.{ext}"

    def expand(self, st: Study) -> list[Declared]:
        return [self]

    def listing(self) -> tuple[str, str]:
        return self.name, self.caption


@dataclass(frozen=True)
class PerSweep:
    """A family of figures, one per sweep that sweeps(st) lists (e.g. the study's sweeps over a config key, each
    by a name safe in a file name): sweep s's figure is Declared(f"{name}_{s}", caption.format(sweep=s),
    make(st, fits, s)). --only takes the family's name: every sweep's figure."""

    name: str
    caption: str
    make: Callable[[Study, dict, str], Figure | None]
    sweeps: Callable[[Study], list[str]]

    def expand(self, st: Study) -> list[Declared]:
        return [Declared(f"{self.name}_{s}", self.caption.format(sweep=s),
                         lambda st_, fits, s=s: self.make(st_, fits, s), family=self.name) for s in self.sweeps(st)]

    def listing(self) -> tuple[str, str]:
        return f"{self.name}_<sweep>", self.caption


# In report.html's order. Adding a figure: its function in its family's module, one line here, a test
# (docs/HACKING.md, "How to add a figure").
FIGURES: list[Declared | PerSweep] = [
    Declared("fig1", "Fig. 1: snapshot of the base case's first member (reinserted grains green).", fig1),
    Declared("fig2", "Fig. 2: outlet velocity profiles v_o(x̄) for each fill height H.", fig2),
    Declared("fig3", "Fig. 3: (a) |v| with streamlines, (b) inertial number I, base case, y ≤ 50.", fig3),
    Declared("fig3_v_error", "Beside Fig. 3: (a) the mean |v|, (b) its relative standard error over the members "
             "v_se/|v| (fields.h5's fields_se), base case, y ≤ 50.", fig3_v_error),
    Declared("fig4", "Fig. 4: v_o(x̄) with the fitted self-similar profile, and v̄_o(x̄) = v_o/√(gD), each D.", fig4),
    Declared("fig5", "Fig. 5: v̄(y) at x̄ = 0 for each D, inset y ≤ 5.", fig5),
    Declared("fig6", "Fig. 6: I(x̄) in the central domain at several heights.", fig6),
    Declared("fig7", "Fig. 7: h_e and v_e (± s.e. over members) for I = 0.0015, 0.1, 0.3.",
             equi_figure(MAIN_I, "h_e", "h_e_se", "v_e", "v_e_se")),
    Declared("fig8", "Fig. 8: v̂_e = v_e/√(g h_e) and v̄_e = v_e/√(gD) (± s.e. over members).",
             equi_figure(MAIN_I, "v_hat_e", "v_hat_e_se", "v_bar_e", "v_bar_e_se")),
    Declared("fig9", "Fig. 9: v̂_r(x̄) with v̄_r insets (± s.e. over members).", fig9),
    Declared("fig10", "Fig. 10: v̂_r at x̄ = 0 against I.", fig10),
    Declared("figS1", "Fig. S1: v̂_r and v̄_r for I = 0.0025, 0.005, 0.01.",
             equi_figure(S1_I, "v_hat_r", None, "v_bar_r")),
    Declared("figS2", "Fig. S2: v̂_r and v̄_r for I = 0.05, 0.15, 0.2, 0.25.",
             equi_figure(S2_I, "v_hat_r", None, "v_bar_r")),
    Declared("fig_beverloo", "Discharge rate W(D) ± s.e. with the weighted 2-D Beverloo fit.", fig_beverloo),
    Declared("fig_mu_I", "Stress ratio μ = τ/P against I, every trusted bin of the D sweep.", fig_mu_i),
    Declared("fig_avalanche_sizes", "Avalanche size distribution P(S ≥ s) per D, log-linear axes (clogging "
             "studies: the members' avalanches pooled).", fig_avalanche_sizes),
    Declared("fig_mean_avalanche", "Mean avalanche size ⟨s⟩ ± s.e. against D, log axis (clogging studies).",
             fig_mean_avalanche),
    Declared("fig_avalanche_law", "⟨s⟩ ± s.e. against D (the censored mean: open avalanches counted) with an "
             "exponential in D, in D² and a power law (D_c − D)^−γ fitted, AIC saying which the data prefer "
             "(clogging studies; fits.json's avalanche_laws).", fig_avalanche_law),
    Declared("fig_avalanche_collapse", "P(S ≥ x) against x/⟨s⟩ for every D on one plot: an exponential law "
             "collapses onto e^(−x/⟨s⟩) (clogging studies).", fig_avalanche_collapse),
    Declared("fig_hopper_v", "Wedge hoppers: the mean speed |v| for each silo.hopper_angle (log scale; walls drawn, "
             "blank below them), titled with the discharge rate ± s.e. (studies sweeping silo.hopper_angle, or "
             "whose base case is a hopper).", fig_hopper_v),
    Declared("fig_hopper_flow", "Wedge hoppers, funnel or mass flow: the fraction of the bins of y ≤ 30 with "
             "|v| < 0.1 and the slowest bin's |v| against silo.hopper_angle.", fig_hopper_flow),
    Declared("fig_block_autocorrelation", "Chains studies: the lag-1 autocorrelation r₁ of the base case's block "
             "means of |v| (a) and I (b) per bin, the bins above 2/√n outlined (blocks independent: r₁ ≈ 0; the "
             "stagnant corners keep their grains from block to block).", fig_block_autocorrelation),
    PerSweep("sweep_rate", "Discharge rate ± s.e. against {sweep}, the study's sweep of that key around its base "
             "case.", sweep_rate, _sweep_keys),
    PerSweep("sweep_outlet", "Scaled outlet profile v_o/v_o(0) against x̄ for each value of {sweep} (does the "
             "collapse of Fig. 4 hold?).", sweep_outlet, _sweep_keys),
    PerSweep("sweep_centreline", "Centreline v(y) and I(y) at x = 0 for each value of {sweep}.", sweep_centreline,
             _sweep_keys),
    PerSweep("sweep_stagnant", f"The stagnant zones' angle to the horizontal (the |v| = {STAGNANT_SPEED:g} boundary "
             "of the mean field, a line fitted on each side; ± s.e. over the members' own fields) against {sweep}, "
             "and the boundaries.", sweep_stagnant, _sweep_keys),
    PerSweep("sweep_avalanche", "Mean avalanche size ⟨s⟩ ± s.e. against {sweep} (clogging studies: the censored "
             "mean and the complete avalanches' mean).", sweep_avalanche, _sweep_keys),
]
NAMES = [f.name for f in FIGURES]  # the declarations' names: --only's choices


def figures_of(st: Study) -> list[Declared]:
    """The study's figures in FIGURES's order, each PerSweep expanded over the study's sweeps."""
    return [f for decl in FIGURES for f in decl.expand(st)]


# ---------------------------------------------------------------- driver


def _pyplot():
    """matplotlib.pyplot on the Agg backend, or (None, why)."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as e:
        return None, f"matplotlib is not importable ({e}); on Debian: apt-get install python3-matplotlib"
    return plt, ""


def load_quietly(study_dir: os.PathLike | str) -> Study:
    """load_study without its warning for cases not merged yet (the callers report Study.skipped)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_study(study_dir)


def render(study_dir: os.PathLike | str, only: list[str] | None = None, log=None, study: Study | None = None) -> dict:
    """Writes DIR/figures/: every figure's CSV, PNG and PDF (only: just the figures, or families, of these
    names), and fits.json. Returns {"csv": [...], "png": [...], "pdf": [...], "skipped": [...], "missing": ""
    or why nothing was drawn}. study: DIR already loaded. Raises SilodemDataError for a folder it cannot read."""
    log = log or sys.stderr
    st = study or load_quietly(study_dir)
    if st.skipped:
        print(f"figures: cases not merged yet, left out: {', '.join(st.skipped)}", file=log)
    out_dir = Path(study_dir) / "figures"
    out_dir.mkdir(parents=True, exist_ok=True)
    result = {"csv": [], "png": [], "pdf": [], "skipped": [], "missing": ""}
    try:
        from ..fits import study_fits

        fits = study_fits(st)
        write_atomic(out_dir / "fits.json", json.dumps(fits, indent=2, allow_nan=False) + "\n")
        result["fits"] = str(out_dir / "fits.json")
    except ImportError as e:
        fits = {}
        result["missing"] = f"scipy is not importable ({e}); on Debian: apt-get install python3-scipy. "
        print(f"figures: no fits.json: {result['missing']}", file=log)
    figs = []
    for decl in figures_of(st):
        if only and decl.name not in only and decl.family not in only:
            continue
        f = decl.make(st, fits)
        if f is None:
            print(f"figures: {decl.name} skipped (its tables are missing in {study_dir})", file=log)
            result["skipped"].append(decl.name)
            continue
        write_atomic(decl.file(out_dir, "csv"), f.csv())
        result["csv"].append(str(decl.file(out_dir, "csv")))
        figs.append((decl, f))
    plt, why = _pyplot()
    if plt is None:
        result["missing"] += why
        print(f"figures: {why}: wrote only the CSVs (and fits.json) in {out_dir}", file=log)
        return result
    _style(plt)
    for decl, f in figs:
        fig = f.draw(plt, f.data())
        for ext in ("png", "pdf"):
            target = decl.file(out_dir, ext)
            write_atomic(target, lambda out: fig.savefig(out, dpi=DPI, format=ext))
            fig.set_layout_engine("none")  # the PDF keeps the PNG's layout (same size in inches): half the work
            result[ext].append(str(target))
        plt.close(fig)
    return result


def command(argv: list[str] | None, parser, draw: Callable) -> int:
    """The command line of the figure commands (figures, clog_figures): parses argv with parser (whose prog
    ends in the command's name), draws with draw(args) (render()'s result) and returns the exit status: 2 for a
    folder it cannot read, 1 for an output it cannot write or when matplotlib is missing, else 0."""
    a = parser.parse_args(argv)
    prog = parser.prog.rsplit(".", 1)[-1]

    def act() -> int:
        r = draw(a)
        if r["missing"] and not r["png"]:
            return 1
        print(f"{prog}: {len(r['png'])} PNGs (and PDFs) in {Path(a.dir) / 'figures'}")
        return 0

    return run_command(prog, act)


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.figures",
                                description="Draw the paper's figures (and Beverloo, mu(I)) of a silodem study "
                                            "folder into DIR/figures/: figX.png, figX.pdf, figX.csv, fits.json.")
    p.add_argument("dir", help="study folder (from `silodem study`): D<D>-H<H>/merged/ case folders and study.json")
    p.add_argument("--only", action="append", choices=NAMES, help="draw only this figure (repeatable)")
    return command(argv, p, lambda a: render(a.dir, a.only))


__doc__ += "\n" + "".join(f"  {name:<14} {caption}\n" for name, caption in (f.listing() for f in FIGURES))
