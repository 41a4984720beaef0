# Owns: the clogging study's figures (avalanche size distribution per D, mean avalanche size against D).
# Not here: the paper's figures (figures.py), the pooling of members (silodem's merged/avalanches.csv).
"""Figures of a clogging study (configs/clogging.toml): `python3 -m silodem.clog_figures DIR`.

Reads DIR/study.json's cases and each case's pooled avalanches, DIR/<case>/merged/avalanches.csv (member,size:
the counted avalanches of every member, as `silodem ensemble` pools them) and merged/summary.json, and writes
into DIR/figures/ for each figure its CSV (the points drawn), PNG and PDF:

  fig_avalanche_sizes   the survival function P(S >= s) of the avalanche size s per D, log-linear axes (an
                        exponential tail, as in 2-D experiments, is a straight line)
  fig_mean_avalanche    the mean avalanche size <s> +- s.e. against D, log axis (1/<s> is the clogging
                        probability per grain)

Exit status 2 for a folder that is not a clogging study (no study.json, or no case with avalanches), 1 when
matplotlib is missing (the CSVs are written all the same).
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from pathlib import Path

from .errors import SilodemDataError
from .figures import write_atomic

DPI = 150
FIGURES = ("fig_avalanche_sizes", "fig_mean_avalanche")


def _cell(v: float) -> str:
    return "%.10g" % v if math.isfinite(v) else "NaN"


def _csv_text(columns: list[str], rows: list[list[float]]) -> str:
    return "\n".join([",".join(columns)] + [",".join(_cell(float(v)) for v in r) for r in rows]) + "\n"


def load_clogging_study(study_dir: os.PathLike | str) -> list[dict]:
    """[{"D", "name", "sizes": [...], "summary": {...}}] per case with pooled avalanches, in D order."""
    d = Path(study_dir)
    manifest = d / "study.json"
    if not manifest.exists():
        raise SilodemDataError(manifest, "missing (not a study folder)")
    cases = []
    for c in json.loads(manifest.read_text()).get("cases", []):
        merged = d / c["name"] / "merged"
        table = merged / "avalanches.csv"
        if not table.exists():
            continue
        with open(table, newline="") as f:
            rows = list(csv.DictReader(f))
        if rows and set(rows[0]) != {"member", "size"}:
            raise SilodemDataError(table, f"columns {sorted(rows[0])}, expected member,size")
        summary = json.loads((merged / "summary.json").read_text())
        cases.append({"D": float(c["D"]), "name": c["name"], "sizes": sorted(float(r["size"]) for r in rows),
                      "summary": summary})
    if not cases:
        raise SilodemDataError(d, "no case has merged/avalanches.csv (was the study run with clog.enabled?)")
    return sorted(cases, key=lambda c: c["D"])


def survival_rows(cases: list[dict]) -> list[list[float]]:
    """D, s, P(S >= s) at each distinct pooled size s of each case."""
    rows = []
    for c in cases:
        s = c["sizes"]
        n = len(s)
        for k, v in enumerate(s):
            if k == 0 or v != s[k - 1]:
                rows.append([c["D"], v, (n - k) / n])
    return rows


def mean_rows(cases: list[dict]) -> list[list[float]]:
    """D, n, <s>, se, clogging probability, its se (the merged summary's keys)."""
    def num(j, k):
        v = j.get(k)
        return float(v) if isinstance(v, (int, float)) else math.nan
    return [[c["D"], num(c["summary"], "avalanches"), num(c["summary"], "mean_avalanche_size"),
             num(c["summary"], "mean_avalanche_size_se"), num(c["summary"], "clogging_probability"),
             num(c["summary"], "clogging_probability_se")] for c in cases]


def render(study_dir: os.PathLike | str, log=None) -> dict:
    log = log or sys.stderr
    cases = load_clogging_study(study_dir)
    out = Path(study_dir) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    surv = survival_rows(cases)
    means = mean_rows(cases)
    write_atomic(out / "fig_avalanche_sizes.csv", _csv_text(["D", "size", "survival"], surv))
    write_atomic(out / "fig_mean_avalanche.csv",
                 _csv_text(["D", "avalanches", "mean_avalanche_size", "mean_avalanche_size_se",
                            "clogging_probability", "clogging_probability_se"], means))
    result = {"csv": [str(out / f"{n}.csv") for n in FIGURES], "png": [], "pdf": [], "missing": ""}
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError as e:
        result["missing"] = f"matplotlib is not importable ({e}); on Debian: apt-get install python3-matplotlib"
        print(f"clog_figures: {result['missing']}: wrote only the CSVs in {out}", file=log)
        return result
    colours = plt.cm.viridis([k / max(1, len(cases) - 1) * 0.9 for k in range(len(cases))])

    fig1, ax = plt.subplots(figsize=(5.0, 3.8), layout="constrained")
    for c, col in zip(cases, colours):
        pts = [(r[1], r[2]) for r in surv if r[0] == c["D"]]
        if pts:
            ax.step([p[0] for p in pts], [p[1] for p in pts], where="post", color=col,
                    label=f"D = {c['D']:g} (n = {len(c['sizes'])})")
    ax.set_yscale("log")
    ax.set_xlabel("avalanche size s [grains]")
    ax.set_ylabel(r"$P(S \geq s)$")
    ax.legend(fontsize=8)

    fig2, ax2 = plt.subplots(figsize=(5.0, 3.8), layout="constrained")
    ok = [r for r in means if math.isfinite(r[2])]
    ax2.errorbar([r[0] for r in ok], [r[2] for r in ok], yerr=[r[3] if math.isfinite(r[3]) else 0 for r in ok],
                 marker="o", capsize=3, color="k")
    ax2.set_yscale("log")
    ax2.set_xlabel("orifice width D [d]")
    ax2.set_ylabel(r"mean avalanche size $\langle s \rangle$ [grains]")

    for name, fig in zip(FIGURES, (fig1, fig2)):
        for ext in ("png", "pdf"):
            target = out / f"{name}.{ext}"
            write_atomic(target, lambda out_file: fig.savefig(out_file, dpi=DPI, format=ext))
            result[ext].append(str(target))
        plt.close(fig)
    return result


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.clog_figures",
                                description="Draw a clogging study's figures into DIR/figures/.")
    p.add_argument("dir", help="study folder of configs/clogging.toml (study.json, D<D>-H<H>/merged/)")
    a = p.parse_args(argv)
    try:
        r = render(a.dir)
    except SilodemDataError as e:
        print(f"clog_figures: {e}", file=sys.stderr)
        return 2
    if r["missing"]:
        return 1
    print(f"clog_figures: {len(r['png'])} PNGs (and PDFs) in {Path(a.dir) / 'figures'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
