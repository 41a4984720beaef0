"""Loaders for silodem's output folders: one run (or an ensemble's merged/) and a study.

A run folder (`silodem run --out DIR`, an ensemble's `member-NNN/`, or its `merged/`) holds
    fields.h5          coarse-grained fields, raw sums, per-member fields and every field's standard error of a
                       merge (format silodem-fields-1)
    summary.json       rates, timings, counts
    config.toml        the resolved config (members and single runs; a merge keeps member 0's in fields.h5)
    discharge.csv      one row per exit (members and single runs)
    snapshot.csv       the final state (when output.snapshot_every > 0)
    tables/*.csv       outlet_velocity, centreline, inertial_profiles, equi_inertial,
                       relative_velocity_centre, field
A study folder (`silodem study --out DIR`) holds study.json (the cases, the sweeps and wall times) and one
ensemble folder D<D>-H<H>/ per case with member-NNN/ folders and merged/.
"""

from __future__ import annotations

import json
import os
import re
import tomllib
import warnings
from dataclasses import dataclass, field
from io import StringIO
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from .errors import CorruptFileError, MissingFileError
from .fields_h5 import FIELDS_FORMATS, read_fields_h5  # noqa: F401 (silodem.data.read_fields_h5, as before)

_MEMBER_RE = re.compile(r"member-(\d+)")
_CASE_RE = re.compile(r"D([0-9.]+)-H([0-9.]+)")


# ---------------------------------------------------------------- file readers


def _require(path: Path, what: str = "missing") -> Path:
    if not path.exists():
        raise MissingFileError(path, what)
    return path


def read_json(path: os.PathLike | str) -> dict:
    """A JSON object from `path`; MissingFileError or CorruptFileError (truncated, not JSON, not an object)."""
    path = Path(path)
    _require(path)
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise CorruptFileError(path, f"not valid JSON (truncated or corrupt): {e}") from None
    if not isinstance(obj, dict):
        raise CorruptFileError(path, "not a JSON object")
    return obj


def read_toml(path: os.PathLike | str) -> dict:
    path = Path(path)
    _require(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise CorruptFileError(path, f"not valid TOML (truncated or corrupt): {e}") from None


def read_csv(path: os.PathLike | str) -> pd.DataFrame:
    """One of silodem's CSVs (header line, then rows; `nan` for a missing value). Refuses a file that is
    empty, does not end with a newline (silodem writes its files atomically, so that means truncated) or
    has a row with another number of fields than the header."""
    path = Path(path)
    _require(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise CorruptFileError(path, "not a text CSV") from None
    if not text:
        raise CorruptFileError(path, "empty (no header line)")
    if not text.endswith("\n"):
        raise CorruptFileError(path, "truncated: the last line has no newline")
    lines = text.splitlines()
    ncols = lines[0].count(",") + 1
    for i, line in enumerate(lines[1:], start=2):
        if line.count(",") + 1 != ncols:
            raise CorruptFileError(path, f"line {i} has {line.count(',') + 1} fields, the header {ncols}")
    df = pd.read_csv(StringIO(text), na_values=["nan", "NaN", "-nan"], keep_default_na=True)
    df.columns = [c.strip() for c in df.columns]
    return df


# ---------------------------------------------------------------- a run


@dataclass
class Run:
    """One run folder (a single run, an ensemble member, or an ensemble's merged/).

    fields        xarray.Dataset on (y, x): every field of fields.h5 with its `units` attribute, NaN where the
                  bin is untrusted, and NAME_se beside each NAME: its standard error over a merge's members
                  (same units; NaN for a single run and where fewer than 2 members have the bin);
                  coordinates x, y in d; the file's root attributes in .attrs
    accumulators  xarray.Dataset of the raw sums (stream_quadrants on (y, x, q))
    members       xarray.Dataset of a merge's per-member fields on (member, y, x), else None
    tables        {name: pandas.DataFrame}: tables/<name>.csv and the folder's own CSVs (discharge, snapshot)
    summary       dict of summary.json
    config        dict of config.toml (for a merge, of member 0's config stored in fields.h5)
    """

    path: Path
    fields: xr.Dataset
    accumulators: xr.Dataset
    members: xr.Dataset | None
    tables: dict[str, pd.DataFrame]
    summary: dict
    config: dict

    @property
    def is_merged(self) -> bool:
        return self.members is not None or int(self.fields.attrs.get("members", 1)) > 1

    def __repr__(self) -> str:
        f = self.fields
        return (f"<silodem.Run {self.path} ({f.sizes['y']} x {f.sizes['x']} bins, "
                f"{int(f.attrs.get('members', 1))} member(s), tables: {', '.join(sorted(self.tables))})>")


def load_run(path: os.PathLike | str) -> Run:
    """Loads a run folder. Raises MissingFileError (no folder, no fields.h5, no summary.json),
    CorruptFileError (a truncated or unreadable file) or UnknownFormatError (fields.h5 of another format)."""
    path = Path(path)
    if not path.is_dir():
        raise MissingFileError(path, "not a directory (expected a silodem run folder)" if path.exists() else
                               "missing (expected a silodem run folder)")
    fields, acc, members = read_fields_h5(_require(path / "fields.h5", "missing (is this a silodem run folder?)"))
    summary = read_json(path / "summary.json")
    if (path / "config.toml").exists():
        config = read_toml(path / "config.toml")
    else:
        try:
            config = tomllib.loads(str(fields.attrs.get("config", "")))
        except tomllib.TOMLDecodeError as e:
            raise CorruptFileError(path / "fields.h5", f"attribute 'config' is not valid TOML: {e}") from None
    tables: dict[str, pd.DataFrame] = {}
    for csv in sorted(path.glob("*.csv")):
        tables[csv.stem] = read_csv(csv)
    if (path / "tables").is_dir():
        for csv in sorted((path / "tables").glob("*.csv")):
            tables[csv.stem] = read_csv(csv)
    return Run(path=path, fields=fields, accumulators=acc, members=members, tables=tables, summary=summary,
               config=config)


# ---------------------------------------------------------------- a study


def _member_dirs(case_dir: Path) -> list[Path]:
    """Finished members (member-<digits>/ with summary.json), in member order; never member-NNN.tmp."""
    out = []
    for p in case_dir.iterdir():
        m = _MEMBER_RE.fullmatch(p.name)
        if m and p.is_dir() and (p / "summary.json").exists():
            out.append((int(m.group(1)), p))
    return [p for _, p in sorted(out)]


@dataclass
class Case:
    """One case of a study: an ensemble folder D<D>-H<H>/.

    D, H [d], N (grains); merged: the Run of merged/; member_dirs and member_summaries (summary.json of every
    finished member, in member order); wall_seconds: the case's entry of study.json's wall_seconds, if any."""

    name: str
    D: float
    H: float
    N: int | None
    path: Path
    merged: Run
    member_dirs: list[Path]
    member_summaries: list[dict]
    wall_seconds: dict | None = None

    @property
    def members(self) -> int:
        return len(self.member_dirs)

    def member(self, k: int) -> Run:
        """Loads member k's folder as a Run."""
        return load_run(self.member_dirs[k])

    def table(self, name: str) -> pd.DataFrame | None:
        """merged/tables/<name>.csv as a DataFrame, or None when the case has no such table."""
        return self.merged.tables.get(name)

    def member_values(self, key: str) -> np.ndarray:
        """summary.json[key] of every member (NaN where absent or null)."""
        vals = []
        for s in self.member_summaries:
            v = s.get(key)
            vals.append(float(v) if isinstance(v, (int, float)) else np.nan)
        return np.asarray(vals, dtype=float)

    def blocks(self) -> pd.DataFrame | None:
        """A case of a chains study (study.protocol = "chains"): one row per block, in member order, with its
        member folder's name, chain, block and discharge_rate (summary.json); None when the members are not
        blocks."""
        rows = []
        for d, s in zip(self.member_dirs, self.member_summaries):
            if not isinstance(s.get("chain"), int) or not isinstance(s.get("block"), int):
                return None
            r = s.get("discharge_rate")
            rows.append({"member": Path(d).name, "chain": s["chain"], "block": s["block"],
                         "discharge_rate": float(r) if isinstance(r, (int, float)) else np.nan})
        return pd.DataFrame(rows) if rows else None

    @property
    def block_autocorrelation(self) -> dict | None:
        """merged/summary.json's block_autocorrelation (chains studies): the lag-1 autocorrelation of the block
        means, {chains, blocks, threshold, discharge_rate, v: {bins, beyond, median}, I: {...}}; None otherwise.
        Per bin: table("block_autocorrelation") (x, y, v, I)."""
        return self.merged.summary.get("block_autocorrelation")

    def __repr__(self) -> str:
        return f"<silodem.Case {self.name}: D = {self.D:g}, H = {self.H:g}, N = {self.N}, {self.members} members>"


@dataclass
class Study:
    """A study folder. cases: every merged case; orifice_sweep_height (H of the D sweep) and
    height_sweep_orifice (D of the H sweep); manifest: study.json (None without one); skipped: cases listed
    but not merged yet."""

    path: Path
    cases: list[Case]
    orifice_sweep_height: float
    height_sweep_orifice: float
    manifest: dict | None = None
    skipped: list[str] = field(default_factory=list)

    @property
    def protocol(self) -> str:
        """"members" or "chains" (study.json's chains.protocol; "members" without it)."""
        return str(((self.manifest or {}).get("chains") or {}).get("protocol", "members"))

    @property
    def chains(self) -> int | None:
        """Chains per case of a chains study (study.json), else None."""
        c = ((self.manifest or {}).get("chains") or {}).get("chains")
        return int(c) if isinstance(c, int) else None

    def d_sweep(self) -> list[Case]:
        return sorted((c for c in self.cases if c.H == self.orifice_sweep_height), key=lambda c: c.D)

    def h_sweep(self) -> list[Case]:
        return sorted((c for c in self.cases if c.D == self.height_sweep_orifice), key=lambda c: c.H)

    def base(self) -> Case | None:
        """The case both sweeps share (D = height_sweep_orifice, H = orifice_sweep_height), if merged."""
        for c in self.cases:
            if c.D == self.height_sweep_orifice and c.H == self.orifice_sweep_height:
                return c
        return None

    def __getitem__(self, name: str) -> Case:
        for c in self.cases:
            if c.name == name:
                return c
        raise KeyError(name)

    def case_table(self) -> pd.DataFrame:
        """One row per case: name, D, H, N, members, discharge rates (grains and mass per unit time) +- s.e.
        from merged/summary.json, and the case's wall time from study.json."""
        rows = []
        for c in self.cases:
            s = c.merged.summary
            ws = (c.wall_seconds or {}).get("wall_seconds")
            rows.append({"case": c.name, "D": c.D, "H": c.H, "N": c.N, "members": c.members,
                         "discharge_rate": s.get("discharge_rate"), "discharge_rate_se": s.get("discharge_rate_se"),
                         "discharge_mass_rate": s.get("discharge_mass_rate"),
                         "discharge_mass_rate_se": s.get("discharge_mass_rate_se"),
                         "wall_seconds": ws})
        return pd.DataFrame(rows).astype({c: float for c in ("discharge_rate", "discharge_rate_se",
                                                              "discharge_mass_rate", "discharge_mass_rate_se",
                                                              "wall_seconds")})

    def __repr__(self) -> str:
        return f"<silodem.Study {self.path}: {len(self.cases)} cases ({', '.join(c.name for c in self.cases)})>"


def _num(obj: dict, key: str, where: Path) -> float:
    v = obj.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        raise CorruptFileError(where, f"no number '{key}'")
    return float(v)


def load_study(path: os.PathLike | str) -> Study:
    """Loads a study folder: every case with merged/ (its Run, member folders and summaries). The cases
    come from study.json; without it, from the D<D>-H<H>/ folders (the D sweep at the most common H, the H
    sweep at the largest D, as `silodem figures` does). A listed case not merged yet is skipped with a
    warning (Study.skipped). Raises MissingFileError (no folder, no merged case), CorruptFileError (a
    truncated study.json, summary or table) or UnknownFormatError (a fields.h5 of another format)."""
    path = Path(path)
    if not path.is_dir():
        raise MissingFileError(path, "missing (expected a silodem study folder)" if not path.exists() else
                               "not a directory (expected a silodem study folder)")
    manifest = None
    listed: list[tuple[str, float, float, int | None]] = []
    timing: dict = {}
    mpath = path / "study.json"
    if mpath.exists():
        manifest = read_json(mpath)
        sweep_h = _num(manifest, "orifice_sweep_height", mpath)
        sweep_d = _num(manifest, "height_sweep_orifice", mpath)
        cases = manifest.get("cases")
        if not isinstance(cases, list):
            raise CorruptFileError(mpath, "no list 'cases'")
        for c in cases:
            if not isinstance(c, dict) or not isinstance(c.get("name"), str):
                raise CorruptFileError(mpath, f"a case without a name: {c!r}")
            listed.append((c["name"], _num(c, "D", mpath), _num(c, "H", mpath),
                           int(c["N"]) if isinstance(c.get("N"), int) else None))
        timing = (manifest.get("wall_seconds") or {}).get("cases", {}) or {}
    else:
        per_h: dict[float, int] = {}
        sweep_d = 0.0
        for p in sorted(path.iterdir()):
            m = _CASE_RE.fullmatch(p.name)
            if m and p.is_dir():
                D, H = float(m.group(1)), float(m.group(2))
                listed.append((p.name, D, H, None))
                per_h[H] = per_h.get(H, 0) + 1
                sweep_d = max(sweep_d, D)
        sweep_h = max(per_h, key=lambda h: (per_h[h], -h)) if per_h else 0.0
    out: list[Case] = []
    skipped: list[str] = []
    for name, D, H, N in listed:
        cdir = path / name
        if not (cdir / "merged").is_dir():
            skipped.append(name)
            continue
        merged = load_run(cdir / "merged")
        mdirs = _member_dirs(cdir)
        summaries = [read_json(m / "summary.json") for m in mdirs]
        if N is None and summaries and isinstance(summaries[0].get("particles"), int):
            N = summaries[0]["particles"]
        out.append(Case(name=name, D=D, H=H, N=N, path=cdir, merged=merged, member_dirs=mdirs,
                        member_summaries=summaries, wall_seconds=timing.get(name)))
    if skipped:
        warnings.warn(f"{path}: cases not merged yet, skipped: {', '.join(skipped)}", stacklevel=2)
    if not out:
        raise MissingFileError(path, "no merged cases (expected D<D>-H<H>/merged/ folders from `silodem study`)")
    return Study(path=path, cases=out, orifice_sweep_height=sweep_h, height_sweep_orifice=sweep_d,
                 manifest=manifest, skipped=skipped)
