"""report.html: one self-contained page (every figure embedded, the case table, the fits, provenance)."""

from __future__ import annotations

import html
import re

import silodem
from silodem import figures, report


def test_report_is_self_contained(rendered, tmp_path):
    study, result = rendered
    out = report.write_report(study, tmp_path / "r.html")
    text = out.read_text()
    assert text.startswith("<!DOCTYPE html>")
    # No sweeps here: no PerSweep family's figure; no [clog]: the clogging figures skipped.
    drawn = [f for f in figures.figures_of(figures.load_quietly(study)) if f.name not in result["skipped"]]
    assert len(re.findall(r'src="data:image/png;base64,', text)) == len(drawn)
    # Each figure under its declared caption (figures.FIGURES), in the declared order.
    captions = [f"<figcaption>{html.escape(f.caption)} Data: <code>figures/{f.name}.csv</code>" for f in drawn]
    assert all(c in text for c in captions)
    assert sorted(captions, key=text.index) == captions
    # Nothing fetched from elsewhere: no external src/href.
    assert not re.search(r'(src|href)="(?!data:)', text)
    st = silodem.load_study(study)
    for c in st.cases:
        assert f"<td class=\"l\">{c.name}</td>" in text
        r = c.merged.summary["discharge_rate"]
        assert f"{r:.4g} ± " in text, c.name
    assert "Beverloo" in text and "Outlet profile" in text and "Provenance" in text
    assert report.main([str(study), "--out", str(tmp_path / "r2.html")]) == 0


def test_silodem_report_command(rendered, tmp_path):
    """`silodem report DIR --out FILE` runs the same module through the binary."""
    from conftest import run_silodem

    study, result = rendered
    out = tmp_path / "via-binary.html"
    run_silodem("report", str(study), "--out", str(out))
    text = out.read_text()
    drawn = [f for f in figures.figures_of(figures.load_quietly(study)) if f.name not in result["skipped"]]
    assert len(re.findall(r'src="data:image/png;base64,', text)) == len(drawn)
