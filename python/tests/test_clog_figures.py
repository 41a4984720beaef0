# Owns: tests of the clogging figures (figures/clogging.py's fig_avalanche_sizes, fig_mean_avalanche) and the thin
# `python3 -m silodem.clog_figures` command, on the tiny study given pooled avalanches by hand.
# Not here: the pooling itself (tests/run/test_clogging.cpp), the paper's figures (test_figures.py).
import json
import math
import shutil

import pytest

from silodem import clog_figures, figures
from silodem.errors import SilodemDataError
from test_figures import CHAINS, HOPPERS
from test_load import parse_csv

SIZES = [[3, 5, 9, 2], [30, 50, 90]]  # pooled sizes of the D sweep's first two cases


@pytest.fixture
def clogging_study(tiny_study, tmp_path):
    """A copy of the tiny study whose first two D-sweep cases pooled avalanches (merged/avalanches.csv and the
    summary keys, as `silodem ensemble` writes them with clog.enabled); the others have none."""
    s = tmp_path / "s"
    shutil.copytree(tiny_study, s, ignore=shutil.ignore_patterns("figures"))
    cases = figures.load_quietly(s).d_sweep()
    assert len(cases) >= 2
    for c, sizes in zip(cases, SIZES):
        m = c.path / "merged"
        (m / "avalanches.csv").write_text("member,size\n" + "".join(f"{k % 2},{v}\n" for k, v in enumerate(sizes)))
        summary = json.loads((m / "summary.json").read_text())
        mean = sum(sizes) / len(sizes)
        summary.update({"avalanches": len(sizes), "mean_avalanche_size": mean, "mean_avalanche_size_se": 1.0,
                        "clogging_probability": 1 / mean, "clogging_probability_se": None})
        (m / "summary.json").write_text(json.dumps(summary))
    return s, [c.D for c in cases[:2]]


def test_survival_function_and_means(clogging_study):
    s, Ds = clogging_study
    st = figures.load_quietly(s)
    surv = figures.fig_avalanche_sizes(st, {})
    assert surv.columns == ["D", "size", "survival"]
    assert [(r[1], r[2]) for r in surv.rows if r[0] == Ds[0]] == [(2.0, 1.0), (3.0, 0.75), (5.0, 0.5), (9.0, 0.25)]
    means = figures.fig_mean_avalanche(st, {})
    assert means.columns == ["D", "avalanches", "mean_avalanche_size", "mean_avalanche_size_se",
                             "clogging_probability", "clogging_probability_se"]
    assert [r[0] for r in means.rows] == Ds, "only the cases with avalanches"
    assert [r[2] for r in means.rows] == [4.75, 170 / 3]
    assert math.isnan(means.rows[0][5]), "a null s.e. is NaN"


def test_figures_draws_them_beside_the_others(clogging_study):
    pytest.importorskip("matplotlib")
    s, Ds = clogging_study
    r = figures.render(s)
    assert r["skipped"] == list(HOPPERS + CHAINS), "every figure but the hoppers' and the chains'"
    for name in clog_figures.FIGURES:
        assert (s / "figures" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (s / "figures" / f"{name}.pdf").exists()
    _, mean = parse_csv(s / "figures" / "fig_mean_avalanche.csv")
    assert list(mean[:, 0]) == Ds


def test_the_thin_command_draws_only_the_clogging_figures(clogging_study):
    pytest.importorskip("matplotlib")
    s, _ = clogging_study
    assert clog_figures.main([str(s)]) == 0
    assert sorted(p.name for p in (s / "figures").glob("*.png")) == sorted(f"{n}.png" for n in clog_figures.FIGURES)


def test_a_study_without_avalanches_is_refused(tiny_study, tmp_path):
    s = tmp_path / "plain"
    shutil.copytree(tiny_study, s, ignore=shutil.ignore_patterns("figures"))
    st = figures.load_quietly(s)
    assert figures.fig_avalanche_sizes(st, {}) is None and figures.fig_mean_avalanche(st, {}) is None
    with pytest.raises(SilodemDataError):
        clog_figures.render(s)
    assert clog_figures.main([str(s)]) == 2
