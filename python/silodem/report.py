"""One self-contained report.html for a study: `python3 -m silodem.report DIR` (what `silodem report DIR` runs).

The page embeds every figure (PNG as data: URIs, so it reads offline and can be mailed), the case table
(D, H, N, members, wall time, discharge rates +- s.e.), the fits (figures/fits.json) and the provenance of
the members (summary.json's version, commit, compiler, CPU, kernel, ...). Figures or fits missing in
DIR/figures are drawn first (silodem.figures). Exit status: 0; 1 when the figures cannot be drawn
(matplotlib missing: the report is still written, without pictures); 2 when DIR cannot be read.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import sys
from datetime import datetime, timezone
from pathlib import Path

from . import __version__, figures
from .data import Study
from .errors import run_command

# summary.json's provenance keys (`silodem --version` and the run's machine); the report groups members by the
# build-and-machine part and shows the per-run part (host, threads, start, command line) of the first member.
PROVENANCE_KEYS = ("version", "git_commit", "compiler", "compiler_flags", "cpu_model", "kernel", "threads", "host",
                   "started_utc", "command_line")

CSS = """
body { font-family: DejaVu Sans, Helvetica, Arial, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ddd; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f3f3f3; } td.l, th.l { text-align: left; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #444; }
code { background: #f6f6f6; padding: 0 .2em; }
.note { color: #666; font-size: .9em; }
"""


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "NaN" if not math.isfinite(v) else f"{v:.{digits}g}"
    return html.escape(str(v))


def _pm(v, e, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if e is None or (isinstance(e, float) and not math.isfinite(e)):
        return f"{_fmt(v, digits)} ± NaN"
    return f"{_fmt(v, digits)} ± {_fmt(e, 2)}"


def _table(header: list[str], rows: list[list[str]], left: int = 1) -> str:
    th = "".join(f'<th class="l">{h}</th>' if i < left else f"<th>{h}</th>" for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(f'<td class="l">{c}</td>' if i < left else f"<td>{c}</td>"
                                    for i, c in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><tr>{th}</tr>{body}</table>"


def _cases_html(st: Study) -> str:
    t = st.case_table()
    rows = []
    for _, r in t.iterrows():
        rows.append([html.escape(r["case"]), _fmt(r["D"]), _fmt(r["H"]), _fmt(r["N"] if r["N"] == r["N"] else None),
                     str(int(r["members"])), _fmt(r["wall_seconds"], 4),
                     _pm(r["discharge_rate"], r["discharge_rate_se"]),
                     _pm(r["discharge_mass_rate"], r["discharge_mass_rate_se"])])
    return _table(["case", "D [d]", "H [d]", "N", "members", "wall time [s]", "discharge rate [grains/√(d/g)]",
                   "mass rate W [ρ d²/√(d/g)]"], rows)


def _fits_html(fits: dict) -> str:
    if not fits:
        return "<p class='note'>No fits (figures/fits.json is missing: scipy not installed?).</p>"
    out = []
    b = fits.get("beverloo", {})
    p, e = b.get("params", {}), b.get("errors_scaled", {})
    chi = (f"{b['chi2'] / b['dof']:.3g}" if b.get("chi2") is not None and b.get("dof") else "—")
    out.append(f"<p><b>2-D Beverloo law</b> {html.escape(b.get('model', ''))}, over the D sweep at H = "
               f"{_fmt(b.get('H'))}:</p>")
    out.append(_table(["", "C", "k", "χ²/dof", "points", "note"],
                      [["fit", _pm(p.get("C"), e.get("C")), _pm(p.get("k"), e.get("k")), chi, str(b.get("n", 0)),
                        html.escape(b.get("message", ""))]]))
    prof = fits.get("outlet_profile", {})
    rows = []
    for name, c in prof.get("cases", {}).items():
        pp, ee = c.get("params", {}), c.get("errors_scaled", {})
        chi = (f"{c['chi2'] / c['dof']:.3g}" if c.get("chi2") is not None and c.get("dof") else "—")
        rows.append([html.escape(name), _fmt(c.get("D")), _pm(pp.get("v_max"), ee.get("v_max")),
                     _pm(pp.get("nu"), ee.get("nu")), chi, str(c.get("n", 0))])
    out.append(f"<p><b>Outlet profile</b> {html.escape(prof.get('model', ''))}:</p>")
    out.append(_table(["case", "D", "v_max [√(gd)]", "ν", "χ²/dof", "bins"], rows))
    out.append("<p class='note'>Standard errors from the members' scatter (absolute weights), scaled by "
               "√(χ²/dof) when that exceeds 1; NaN with one member.</p>")
    return "".join(out)


def _provenance_html(st: Study) -> str:
    seen: dict[tuple, list[str]] = {}
    for c in st.cases:
        for d, s in zip(c.member_dirs, c.member_summaries):
            key = tuple((k, json.dumps(s.get(k), sort_keys=True)) for k in PROVENANCE_KEYS
                        if k not in ("started_utc", "command_line", "host", "threads"))
            seen.setdefault(key, []).append(f"{c.name}/{d.name}")
    rows = []
    for key, members in seen.items():
        vals = dict(key)
        rows.append([f"{len(members)} member(s)"] + [html.escape(str(json.loads(vals[k])))
                                                      if json.loads(vals[k]) is not None else "—"
                                                      for k, _ in key])
    header = ["members"] + [k for k, _ in next(iter(seen))] if seen else ["members"]
    first = st.cases[0].member_summaries[0] if st.cases and st.cases[0].member_summaries else {}
    extra = ""
    if first:
        extra = ("<p class='note'>First member: started " + _fmt(first.get("started_utc")) + " on host "
                 + _fmt(first.get("host")) + ", " + _fmt(first.get("threads")) + " thread(s), command <code>"
                 + _fmt(first.get("command_line")) + "</code>.</p>")
    if not any(any(json.loads(v) is not None for _, v in key) for key in seen):
        extra += "<p class='note'>These summaries carry no provenance keys (made by a silodem before --version).</p>"
    return _table(header, rows) + extra


def build_html(st: Study, fig_dir: Path) -> str:
    fits = {}
    if (fig_dir / "fits.json").exists():
        fits = json.loads((fig_dir / "fits.json").read_text())
    figs = []
    for f in figures.figures_of(st):  # each figure's name and caption: its declaration in figures.FIGURES
        png = f.file(fig_dir, "png")
        if not png.exists():
            continue
        b64 = base64.b64encode(png.read_bytes()).decode("ascii")
        csv = f.file(Path("figures"), "csv").as_posix()
        figs.append(f'<figure id="{f.name}"><img alt="{f.name}" src="data:image/png;base64,{b64}">'
                    f"<figcaption>{html.escape(f.caption)} Data: <code>{csv}</code>.</figcaption></figure>")
    m = st.manifest or {}
    total = (m.get("wall_seconds") or {}).get("total")
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    head = (f"<p>Study folder <code>{html.escape(str(st.path))}</code>: {len(st.cases)} cases, "
            f"D sweep at H = {_fmt(st.orifice_sweep_height)}, H sweep at D = {_fmt(st.height_sweep_orifice)}"
            + (f", {_fmt(m.get('runs'))} members of {_fmt(m.get('steps'))} recorded steps per case" if m else "")
            + (f", {total:.0f} s of wall time in all" if isinstance(total, (int, float)) else "") + ".</p>")
    if st.skipped:
        head += f"<p class='note'>Not merged yet, left out: {html.escape(', '.join(st.skipped))}.</p>"
    nofig = "" if figs else "<p class='note'>No figures (matplotlib missing?).</p>"
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>silodem study report: {html.escape(st.path.name)}</title><style>{CSS}</style></head><body>"
            f"<h1>silodem study report: {html.escape(st.path.name)}</h1>{head}"
            f"<h2>Cases</h2>{_cases_html(st)}"
            f"<h2>Fits</h2>{_fits_html(fits)}"
            f"<h2>Provenance</h2>{_provenance_html(st)}"
            f"<h2>Figures</h2>{nofig}{''.join(figs)}"
            f"<p class='note'>Written {now} by the silodem Python package {__version__}; self-contained "
            "(figures embedded), readable offline.</p></body></html>\n")


def write_report(study_dir: os.PathLike | str, out: os.PathLike | str | None = None, log=None) -> Path:
    """Draws the missing figures, then writes the report (default DIR/report.html). Returns its path."""
    log = log or sys.stderr
    study_dir = Path(study_dir)
    fig_dir = study_dir / "figures"
    st = figures.load_quietly(study_dir)
    if not (fig_dir / "fits.json").exists() or any(not f.file(fig_dir, "png").exists() for f in figures.figures_of(st)):
        figures.render(study_dir, log=log, study=st)
    target = Path(out) if out else study_dir / "report.html"
    figures.write_atomic(target, build_html(st, fig_dir))
    return target


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python3 -m silodem.report",
                                description="Write one self-contained report.html for a silodem study folder.")
    p.add_argument("dir", help="study folder (from `silodem study`)")
    p.add_argument("--out", help="the HTML file (default DIR/report.html)")
    a = p.parse_args(argv)

    def act() -> int:
        target = write_report(a.dir, a.out)
        html_text = target.read_text()
        print(f"report: {target} ({len(html_text) // 1024} KiB)")
        return 0 if "data:image/png" in html_text else 1

    return run_command("report", act)


if __name__ == "__main__":
    sys.exit(main())
