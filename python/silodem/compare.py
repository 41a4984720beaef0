"""Do two ensembles show the same flow? Bin-by-bin tests of their merged centreline tables and discharge rates.

`python3 -m silodem.compare A B` (A, B: ensemble folders or their merged/) prints, for the discharge rate and each
centreline quantity, how many bins differ by more than Z combined standard errors, how many that would be by
chance (Student t with Welch's degrees of freedom: with 4 members a side, about 5 % of bins at Z = 2.5), and the
mean relative difference with its standard error. bench/compare_fill.sh uses it to compare fill protocols.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from .errors import CorruptFileError, MissingFileError, SilodemDataError

DEFAULT_COLUMNS = ("v", "I", "phi")


@dataclass
class Comparison:
    quantity: str
    bins: int             # bins where both sides have a value and a standard error
    beyond: int           # of those, |a - b| > z * sqrt(se_a^2 + se_b^2)
    expected: float       # bins beyond by chance alone if both sides sample one flow
    rel_diff: float       # mean over bins of (b - a) / a
    rel_diff_se: float    # its standard error (bins taken as independent)


def merged_dir(path: str | Path) -> Path:
    p = Path(path)
    if (p / "merged").is_dir():
        p = p / "merged"
    if not (p / "tables" / "centreline.csv").is_file() or not (p / "summary.json").is_file():
        raise MissingFileError(path, "not an ensemble folder or its merged/ (no tables/centreline.csv and summary.json)")
    return p


def _members(p: Path) -> int:
    return int(json.loads((p / "summary.json").read_text()).get("members", 1))


def compare_columns(a: pd.DataFrame, b: pd.DataFrame, members_a: int, members_b: int,
                    columns=DEFAULT_COLUMNS, z: float = 2.5, where: str = "centreline.csv") -> list[Comparison]:
    """a, b: centreline tables (columns y, q and, for a test, q_se). Bins are matched on y. where: names the
    tables in errors."""
    both = a.merge(b, on="y", suffixes=("_a", "_b"))
    out = []
    for q in columns:
        for t in (a, b):
            if q not in t.columns:
                raise CorruptFileError(where, f"no column {q!r}")
        va, vb = both[f"{q}_a"].to_numpy(float), both[f"{q}_b"].to_numpy(float)
        if f"{q}_se_a" not in both.columns:  # a quantity without a standard error: the mean difference only
            ok = np.isfinite(va) & np.isfinite(vb) & (va != 0)
            rel = (vb[ok] - va[ok]) / va[ok]
            out.append(Comparison(q, int(ok.sum()), 0, float("nan"), float(rel.mean()) if ok.any() else float("nan"),
                                  float(rel.std(ddof=1) / np.sqrt(ok.sum())) if ok.sum() > 1 else float("nan")))
            continue
        sa, sb = both[f"{q}_se_a"].to_numpy(float), both[f"{q}_se_b"].to_numpy(float)
        ok = np.isfinite(va) & np.isfinite(vb) & np.isfinite(sa) & np.isfinite(sb) & (sa > 0) & (sb > 0) & (va != 0)
        va, vb, sa, sb = va[ok], vb[ok], sa[ok], sb[ok]
        comb = np.sqrt(sa**2 + sb**2)
        beyond = int((np.abs(va - vb) > z * comb).sum())
        # Welch-Satterthwaite degrees of freedom per bin, from the members behind each standard error
        dof = comb**4 / (sa**4 / max(members_a - 1, 1) + sb**4 / max(members_b - 1, 1))
        expected = float((2.0 * stats.t.sf(z, dof)).sum())
        rel = (vb - va) / va
        out.append(Comparison(q, int(ok.sum()), beyond, expected, float(rel.mean()) if len(rel) else float("nan"),
                              float(rel.std(ddof=1) / np.sqrt(len(rel))) if len(rel) > 1 else float("nan")))
    return out


def compare_rates(sa: dict, sb: dict, z: float = 2.5) -> Comparison:
    a, b = float(sa["discharge_rate"]), float(sb["discharge_rate"])
    ea, eb = float(sa.get("discharge_rate_se", float("nan"))), float(sb.get("discharge_rate_se", float("nan")))
    comb = float(np.hypot(ea, eb))
    dof = comb**4 / (ea**4 / max(sa.get("members", 2) - 1, 1) + eb**4 / max(sb.get("members", 2) - 1, 1))
    return Comparison("discharge_rate", 1, int(abs(a - b) > z * comb), float(2.0 * stats.t.sf(z, dof)),
                      (b - a) / a, comb / a)


def compare(path_a, path_b, columns=DEFAULT_COLUMNS, z: float = 2.5) -> list[Comparison]:
    pa, pb = merged_dir(path_a), merged_dir(path_b)
    ta = pd.read_csv(pa / "tables" / "centreline.csv")
    tb = pd.read_csv(pb / "tables" / "centreline.csv")
    sa, sb = json.loads((pa / "summary.json").read_text()), json.loads((pb / "summary.json").read_text())
    where = f"{pa / 'tables' / 'centreline.csv'} or {pb / 'tables' / 'centreline.csv'}"
    return [compare_rates(sa, sb, z)] + compare_columns(ta, tb, _members(pa), _members(pb), columns, z, where)


def to_markdown(rows: list[Comparison], z: float) -> str:
    lines = [f"| quantity | bins | beyond {z:g} s.e. | expected by chance | mean (B - A) / A |",
             "|---|---|---|---|---|"]
    for r in rows:
        exp = "" if np.isnan(r.expected) else f"{r.expected:.1f}"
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
    args = ap.parse_args(argv)
    try:
        rows = compare(args.a, args.b, tuple(c for c in args.columns.split(",") if c), args.z)
    except (SilodemDataError, OSError, KeyError, ValueError) as e:
        print(f"silodem.compare: {e}", file=sys.stderr)
        return 2
    print(f"A = {args.a}\nB = {args.b}\n")
    print(to_markdown(rows, args.z))
    return 0


if __name__ == "__main__":
    sys.exit(main())
