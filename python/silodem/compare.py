"""Do two ensembles show the same flow? Bin-by-bin tests of their merged centreline tables and discharge rates.

`python3 -m silodem.compare A B` (A, B: ensemble folders or their merged/) prints, for the discharge rate and each
centreline quantity, how many bins differ by more than Z combined standard errors, how many that would be by
chance (Student t with Welch's degrees of freedom: with 4 members a side, about 5 % of bins at Z = 2.5), and the
mean relative difference (B - A) / A over the bins, weighted by the inverse of each bin's sampling variance, with
its standard error from those variances (bins taken as independent: neighbouring bins are correlated, so read
it as a lower bound). phi has no standard error in the centreline table: its mean difference is unweighted and
its error is the bins' scatter. With --fields, every bin of the 2-D fields (v, I, phi) is tested the same way
against merged/fields.h5's standard errors (fields_se: phi gets its test too), one row per field "NAME (field)".
bench/compare_fill.sh uses it to compare fill protocols; docs/ANALYSIS.md "Chains" to compare chains with members.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from .data import load_run, read_csv, read_json
from .errors import CorruptFileError, MissingFileError, SilodemDataError

DEFAULT_COLUMNS = ("v", "I", "phi")
FIELD_COLUMNS = ("v", "I", "phi")  # --fields: the 2-D fields tested bin by bin with fields_se


@dataclass
class Comparison:
    quantity: str
    bins: int             # bins where both sides have a value and a standard error
    beyond: int           # of those, |a - b| > z * sqrt(se_a^2 + se_b^2)
    expected: float       # bins beyond by chance alone if both sides sample one flow
    rel_diff: float       # mean over bins of (b - a) / a, weighted by 1 / its sampling variance (phi: unweighted)
    rel_diff_se: float    # its standard error (bins taken as independent; phi: the bins' scatter)


def merged_dir(path: str | Path) -> Path:
    p = Path(path)
    if (p / "merged").is_dir():
        p = p / "merged"
    if not (p / "tables" / "centreline.csv").is_file() or not (p / "summary.json").is_file():
        raise MissingFileError(path, "not an ensemble folder or its merged/ (no tables/centreline.csv and summary.json)")
    return p


def read_summary(p: Path) -> dict:
    """A merged (or run) folder's summary.json: discharge_rate, its s.e. (null -> NaN) and members (1 if absent)."""
    f = p / "summary.json"
    s = read_json(f)
    try:
        se = s.get("discharge_rate_se")
        return {"discharge_rate": float(s["discharge_rate"]),
                "discharge_rate_se": float("nan") if se is None else float(se), "members": int(s.get("members", 1))}
    except KeyError as e:
        raise CorruptFileError(f, f"no key {e}") from None
    except (TypeError, ValueError) as e:
        raise CorruptFileError(f, f"a value is not a number ({e})") from None


def _welch_dof(sa, sb, members_a: int, members_b: int):
    """Welch-Satterthwaite degrees of freedom of a - b from the standard errors and the members behind them."""
    sa, sb = np.asarray(sa, float), np.asarray(sb, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (sa**2 + sb**2) ** 2 / (sa**4 / max(members_a - 1, 1) + sb**4 / max(members_b - 1, 1))


def compare_columns(a: pd.DataFrame, b: pd.DataFrame, members_a: int, members_b: int,
                    columns=DEFAULT_COLUMNS, z: float = 2.5, where: str = "centreline.csv",
                    on: tuple[str, ...] = ("y",), label: str = "{q}") -> list[Comparison]:
    """a, b: centreline tables (columns y, q and, for a test, q_se), or any tables of bins keyed by the columns
    `on` (field_table: x, y). Bins are matched on those. where: names the tables in errors; label: each row's
    quantity ("{q} (field)")."""
    both = a.merge(b, on=list(on), suffixes=("_a", "_b"))
    out = []
    for q in columns:
        for t in (a, b):
            if q not in t.columns:
                raise CorruptFileError(where, f"no column {q!r}")
        va, vb = both[f"{q}_a"].to_numpy(float), both[f"{q}_b"].to_numpy(float)
        if f"{q}_se_a" not in both.columns:  # a quantity without a standard error: the mean difference only
            ok = np.isfinite(va) & np.isfinite(vb) & (va != 0)
            rel = (vb[ok] - va[ok]) / va[ok]
            out.append(Comparison(label.format(q=q), int(ok.sum()), 0, float("nan"),
                                  float(rel.mean()) if ok.any() else float("nan"),
                                  float(rel.std(ddof=1) / np.sqrt(ok.sum())) if ok.sum() > 1 else float("nan")))
            continue
        sa, sb = both[f"{q}_se_a"].to_numpy(float), both[f"{q}_se_b"].to_numpy(float)
        ok = np.isfinite(va) & np.isfinite(vb) & np.isfinite(sa) & np.isfinite(sb) & (sa > 0) & (sb > 0) & (va != 0)
        va, vb, sa, sb = va[ok], vb[ok], sa[ok], sb[ok]
        comb = np.sqrt(sa**2 + sb**2)
        beyond = int((np.abs(va - vb) > z * comb).sum())
        expected = float((2.0 * stats.t.sf(z, _welch_dof(sa, sb, members_a, members_b))).sum())
        # (b - a) / a per bin and its sampling variance (first order in the two standard errors)
        rel = (vb - va) / va
        var = (sb**2 + (vb / va) ** 2 * sa**2) / va**2
        w = 1.0 / var
        mean = float((w * rel).sum() / w.sum()) if len(rel) else float("nan")
        se = float(1.0 / np.sqrt(w.sum())) if len(rel) else float("nan")
        out.append(Comparison(label.format(q=q), int(ok.sum()), beyond, expected, mean, se))
    return out


def compare_rates(sa: dict, sb: dict, z: float = 2.5) -> Comparison:
    """sa, sb: read_summary() of each side."""
    a, b = sa["discharge_rate"], sb["discharge_rate"]
    ea, eb = sa["discharge_rate_se"], sb["discharge_rate_se"]
    comb = float(np.hypot(ea, eb))
    if not np.isfinite(comb) or comb == 0.0 or a == 0.0:  # no error to test against (one member, or no exits)
        rel = (b - a) / a if a != 0.0 else float("nan")
        return Comparison("discharge_rate", 0, 0, float("nan"), rel, float("nan"))
    dof = float(_welch_dof(ea, eb, sa["members"], sb["members"]))
    return Comparison("discharge_rate", 1, int(abs(a - b) > z * comb), float(2.0 * stats.t.sf(z, dof)),
                      (b - a) / a, comb / a)


def read_centreline(p: Path) -> pd.DataFrame:
    f = p / "tables" / "centreline.csv"
    t = read_csv(f)
    if "y" not in t.columns:
        raise CorruptFileError(f, "no column 'y'")
    return t


def field_table(p: Path, names=FIELD_COLUMNS) -> pd.DataFrame:
    """A merged folder's fields.h5 as one row per bin: x, y, and each field NAME with NAME_se (fields_se; NaN
    where fewer than 2 members have the bin, or in a merge written before fields_se)."""
    f = load_run(p).fields
    X, Y = np.meshgrid(f["x"].values, f["y"].values)
    cols = {"x": X.ravel(), "y": Y.ravel()}
    for n in names:
        if n not in f or f"{n}_se" not in f:
            raise CorruptFileError(p / "fields.h5", f"no field {n!r} with its standard error")
        cols[n] = f[n].values.ravel()
        cols[f"{n}_se"] = f[f"{n}_se"].values.ravel()
    return pd.DataFrame(cols)


def compare(path_a, path_b, columns=DEFAULT_COLUMNS, z: float = 2.5, fields=()) -> list[Comparison]:
    """The rate, the centreline columns, then (fields: names such as FIELD_COLUMNS) every bin of those fields."""
    pa, pb = merged_dir(path_a), merged_dir(path_b)
    ta, tb = read_centreline(pa), read_centreline(pb)
    sa, sb = read_summary(pa), read_summary(pb)
    where = f"{pa / 'tables' / 'centreline.csv'} or {pb / 'tables' / 'centreline.csv'}"
    rows = [compare_rates(sa, sb, z)] + compare_columns(ta, tb, sa["members"], sb["members"], columns, z, where)
    if fields:
        fa, fb = field_table(pa, fields), field_table(pb, fields)
        rows += compare_columns(fa, fb, sa["members"], sb["members"], fields, z, f"{pa} or {pb} fields.h5",
                                on=("x", "y"), label="{q} (field)")
    return rows


def to_markdown(rows: list[Comparison], z: float) -> str:
    lines = [f"| quantity | bins | beyond {z:g} s.e. | expected by chance | weighted mean (B - A) / A |",
             "|---|---|---|---|---|"]
    for r in rows:
        exp = "" if np.isnan(r.expected) else f"{r.expected:.2f}"
        beyond = "" if np.isnan(r.expected) else str(r.beyond)
        lines.append(f"| {r.quantity} | {r.bins} | {beyond} | {exp} | {100 * r.rel_diff:+.2f} % "
                     f"+- {100 * r.rel_diff_se:.2f} % |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m silodem.compare", description=__doc__.splitlines()[0])
    ap.add_argument("a", help="ensemble folder (or its merged/): the reference")
    ap.add_argument("b", help="ensemble folder (or its merged/) compared with it")
    ap.add_argument("--z", type=float, default=2.5, help="combined standard errors a bin may differ by")
    ap.add_argument("--columns", default=",".join(DEFAULT_COLUMNS), help="centreline columns to compare")
    ap.add_argument("--fields", action="store_true",
                    help=f"also test every bin of the fields {', '.join(FIELD_COLUMNS)} against fields_se")
    args = ap.parse_args(argv)
    try:
        rows = compare(args.a, args.b, tuple(c for c in args.columns.split(",") if c), args.z,
                       FIELD_COLUMNS if args.fields else ())
    except (SilodemDataError, OSError, KeyError, ValueError) as e:
        print(f"silodem.compare: {e}", file=sys.stderr)
        return 2
    print(f"A = {args.a}\nB = {args.b}\n")
    print(to_markdown(rows, args.z))
    return 0


if __name__ == "__main__":
    sys.exit(main())
