# Owns: tests of silodem.clog_figures on a hand-made clogging study folder (pooled avalanches of two cases).
# Not here: the pooling itself (tests/run/test_clogging.cpp), the paper's figures (test_figures.py).
import json

import pytest

from silodem import clog_figures
from silodem.errors import SilodemDataError


def make_study(tmp_path):
    cases = [("D3-H50", 3, [3, 5, 9, 2], 4.75), ("D4-H50", 4, [30, 50, 90], 56.7)]
    (tmp_path / "study.json").write_text(json.dumps({"cases": [{"name": n, "D": d} for n, d, _, _ in cases]}))
    for name, _, sizes, mean in cases:
        m = tmp_path / name / "merged"
        m.mkdir(parents=True)
        (m / "avalanches.csv").write_text("member,size\n" + "".join(f"0,{s}\n" for s in sizes))
        (m / "summary.json").write_text(json.dumps({"avalanches": len(sizes), "mean_avalanche_size": mean,
                                                    "mean_avalanche_size_se": 1.0, "clogging_probability": 1 / mean,
                                                    "clogging_probability_se": None}))
    return tmp_path


def test_survival_function_and_means(tmp_path):
    cases = clog_figures.load_clogging_study(make_study(tmp_path))
    surv = clog_figures.survival_rows(cases)
    d3 = [(s, p) for d, s, p in surv if d == 3]
    assert d3 == [(2.0, 1.0), (3.0, 0.75), (5.0, 0.5), (9.0, 0.25)]
    means = clog_figures.mean_rows(cases)
    assert [r[2] for r in means] == [4.75, 56.7]
    assert means[0][5] != means[0][5]  # a null s.e. is NaN


def test_render_writes_csv_png_pdf(tmp_path):
    pytest.importorskip("matplotlib")
    r = clog_figures.render(make_study(tmp_path))
    assert len(r["png"]) == 2 and len(r["pdf"]) == 2
    assert (tmp_path / "figures" / "fig_mean_avalanche.csv").read_text().startswith("D,avalanches,")


def test_a_study_without_avalanches_is_refused(tmp_path):
    (tmp_path / "study.json").write_text(json.dumps({"cases": [{"name": "D9-H50", "D": 9}]}))
    with pytest.raises(SilodemDataError):
        clog_figures.load_clogging_study(tmp_path)
