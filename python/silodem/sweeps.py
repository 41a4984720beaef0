# Owns: loading a study's [study.sweeps] as xarray: one Dataset per swept key, the key a dimension (rates, outlet
# profile, centreline, fields, stagnant angle, avalanches of every value's merged case). Not here: a run or a study's
# D and H cases (data.py), how the stagnant angle is measured (stagnant.py).
"""A study's sweeps (`[study.sweeps]` of a study config, `silodem study`) as xarray objects.

    import silodem
    mu = silodem.load_sweep("runs/friction-sweep", "contact.mu_p")
    mu.discharge_rate                      # (contact.mu_p,) mean over members, .discharge_rate_se beside it
    mu.v_o.sel({"contact.mu_p": 0.2})      # the outlet profile v_o(x_bar) of one value
    mu.centreline_I                        # (contact.mu_p, y): I on the centreline x = 0
    silodem.load_sweeps("runs/friction-sweep")   # {key: Dataset} for every sweep of the study

Each value of a sweep is a case folder: its own `sweep-<key>-<label>/`, or, for the base case's own value, the base
case D<D>-H<H>/ (study.json's "sweeps" says which). The Dataset's dimension is named by the key; its coordinate holds
the values (numbers ascending; true/false and strings in the config's order), with `case`, `label`, `D`, `H`, `N`
and `members` beside it. Data variables:
    discharge_rate, discharge_rate_se, discharge_mass_rate, discharge_mass_rate_se   (key)  merged/summary.json
    member_discharge_rate                                     (key, member)  each member's summary.json
    stagnant_angle, stagnant_angle_se, stagnant_angle_left, stagnant_angle_right   (key)  [deg] silodem.stagnant
    stagnant_foot, stagnant_foot_se                           (key)   [d] where the zones meet the base
    member_stagnant_angle, member_stagnant_foot               (key, member)  on each member's own |v|
    avalanches, clogs, mean_avalanche_size(_se), mean_avalanche_size_censored(_se), clogging_probability(_se)
                                                              (key)   merged/summary.json ([clog]; else NaN;
                                                                      clogs: the members' sum)
    v_o, v_o_se, v_bar_o, v_bar_o_se                          (key, x_bar)   merged/tables/outlet_velocity.csv
    centreline_<column> (v, v_se, v_bar, v_bar_se, I, I_se, P, P_se, gammadot, gammadot_se, phi, mu, vy)
                                                              (key, y)       merged/tables/centreline.csv
    every field of merged/fields.h5 (v, I, P, phi, ...)       (key, y, x)    NaN where untrusted
Cases of other heights or grids are aligned on the union of their coordinates (NaN where a case has no bin).
attrs: key, base (the base case's value), base_case, study (the folder), skipped (values not merged yet).
"""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from .data import _member_dirs, load_run, read_json
from .errors import CorruptFileError, MissingFileError
from .stagnant import stagnant_angles

_SWEEP_DIR_RE = re.compile(r"sweep-([a-z_]+\.[a-z_0-9]+)-(.+)")
RATE_KEYS = ("discharge_rate", "discharge_rate_se", "discharge_mass_rate", "discharge_mass_rate_se")
CLOG_KEYS = ("avalanches", "clogs", "mean_avalanche_size", "mean_avalanche_size_se", "mean_avalanche_size_censored",
             "mean_avalanche_size_censored_se", "clogging_probability", "clogging_probability_se")
OUTLET_COLUMNS = ("v_o", "v_o_se", "v_bar_o", "v_bar_o_se")
CENTRELINE_COLUMNS = ("v", "v_se", "v_bar", "v_bar_se", "I", "I_se", "P", "P_se", "gammadot", "gammadot_se", "phi",
                      "mu", "vy")


def _label_value(label: str):
    """A folder label read back as its value (study.json holds the typed value; this is the fallback without it)."""
    if label in ("true", "false"):
        return label == "true"
    try:
        return float(label)
    except ValueError:
        return label


def _points(path: Path) -> dict[str, dict]:
    """{key: {"base": value or None, "base_case": name or None, "points": [(value, label, case name)]}} from
    study.json's "sweeps", or without study.json from the sweep-<key>-<label>/ folders (no base point then)."""
    mpath = path / "study.json"
    out: dict[str, dict] = {}
    if mpath.exists():
        manifest = read_json(mpath)
        sweeps = manifest.get("sweeps", [])
        if not isinstance(sweeps, list):
            raise CorruptFileError(mpath, "'sweeps' is not a list")
        for s in sweeps:
            if not isinstance(s, dict) or not isinstance(s.get("key"), str) or not isinstance(s.get("points"), list):
                raise CorruptFileError(mpath, f"a sweep without a key or points: {s!r}")
            pts = []
            for p in s["points"]:
                if not isinstance(p, dict) or not isinstance(p.get("case"), str) or "value" not in p:
                    raise CorruptFileError(mpath, f"sweep {s['key']}: a point without a value or case: {p!r}")
                pts.append((p["value"], str(p.get("label", p["value"])), p["case"]))
            out[s["key"]] = {"base": s.get("base"), "base_case": s.get("base_case"), "points": pts}
        return out
    for p in sorted(path.iterdir()):
        m = _SWEEP_DIR_RE.fullmatch(p.name)
        if m and p.is_dir():
            entry = out.setdefault(m.group(1), {"base": None, "base_case": None, "points": []})
            entry["points"].append((_label_value(m.group(2)), m.group(2), p.name))
    return out


def sweep_keys(path: os.PathLike | str) -> list[str]:
    """The keys a study folder sweeps (study.json's order, which is key order), [] for a study without sweeps."""
    path = Path(path)
    if not path.is_dir():
        raise MissingFileError(path, "missing (expected a silodem study folder)")
    return list(_points(path))


def _member_summaries(case_dir: Path) -> list[dict]:
    return [read_json(p / "summary.json") for p in _member_dirs(case_dir)]


def _number(v) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else np.nan


def _case_dataset(case_dir: Path, key: str) -> xr.Dataset:
    """One value's merged case as a Dataset without the sweep dimension."""
    run = load_run(case_dir / "merged")
    ds = run.fields.copy()
    ds.attrs = {}
    s = run.summary
    for k in RATE_KEYS + CLOG_KEYS:
        ds[k] = ((), _number(s.get(k)))
    members = _member_summaries(case_dir)
    if "clogs" not in s and any("clogs" in m for m in members):  # a merge pools avalanches, not clogs: its members'
        ds["clogs"] = ((), float(sum(_number(m.get("clogs")) for m in members)))
    rates = [_number(m.get("discharge_rate")) for m in members]
    ds["member_discharge_rate"] = (("member",), np.asarray(rates, dtype=float))
    ds = ds.assign_coords(member=("member", np.arange(len(rates))))  # values with fewer members: NaN beyond theirs
    angles = stagnant_angles(run)
    for name, value in (("stagnant_angle", angles.angle), ("stagnant_angle_se", angles.angle_se),
                        ("stagnant_angle_left", angles.left.angle), ("stagnant_angle_right", angles.right.angle),
                        ("stagnant_foot", angles.foot), ("stagnant_foot_se", angles.foot_se)):
        ds[name] = ((), value)
    own = angles.member_angles.size == len(rates)  # else a merge without its members' fields
    for name, values in (("member_stagnant_angle", angles.member_angles), ("member_stagnant_foot", angles.member_feet)):
        ds[name] = (("member",), values if own else np.full(len(rates), np.nan))
    t = run.tables.get("outlet_velocity")
    if t is not None:
        xb = t["x_bar"].to_numpy(dtype=float)
        for c in OUTLET_COLUMNS:
            if c in t:
                ds[c] = (("x_bar",), t[c].to_numpy(dtype=float))
        ds = ds.assign_coords(x_bar=("x_bar", xb))
    t = run.tables.get("centreline")
    if t is not None:
        yc = t["y"].to_numpy(dtype=float)
        cl = xr.Dataset({f"centreline_{c}": (("y",), t[c].to_numpy(dtype=float)) for c in CENTRELINE_COLUMNS if c in t},
                        coords={"y": yc})
        ds = xr.merge([ds, cl], join="outer", compat="override")
    return ds


def load_sweep(path: os.PathLike | str, key: str) -> xr.Dataset:
    """The sweep of `key` in the study folder `path` as one Dataset with `key` as a dimension (see the module's
    doc). A value whose case has no merged/ yet is skipped with a warning (attrs["skipped"]). Raises KeyError
    (the study does not sweep `key`), MissingFileError (no folder, no merged value), CorruptFileError."""
    path = Path(path)
    if not path.is_dir():
        raise MissingFileError(path, "missing (expected a silodem study folder)")
    sweeps = _points(path)
    if key not in sweeps:
        raise KeyError(f"{path} has no sweep of '{key}' (its sweeps: {', '.join(sweeps) or 'none'})")
    entry = sweeps[key]
    parts, values, labels, cases, skipped = [], [], [], [], []
    manifest = read_json(path / "study.json") if (path / "study.json").exists() else {}
    meta = {p["case"]: p for s in manifest.get("sweeps", []) if s.get("key") == key for p in s["points"]}
    for value, label, case in entry["points"]:
        if not (path / case / "merged").is_dir():
            skipped.append(label)
            continue
        ds = _case_dataset(path / case, key).expand_dims(key)
        m = meta.get(case, {})
        ds = ds.assign_coords({"D": (key, [_number(m.get("D"))]), "H": (key, [_number(m.get("H"))]),
                               "N": (key, [_number(m.get("N"))]), "members": (key, [ds.sizes.get("member", 0)])})
        parts.append(ds)
        values.append(value)
        labels.append(label)
        cases.append(case)
    if skipped:
        warnings.warn(f"{path}: sweep {key}: values not merged yet, skipped: {', '.join(skipped)}", stacklevel=2)
    if not parts:
        raise MissingFileError(path, f"sweep {key}: no value has a merged case yet")
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    order = list(np.argsort(np.asarray(values, dtype=float), kind="stable")) if numeric else list(range(len(values)))
    coord = np.asarray([values[i] for i in order], dtype=float if numeric else object)
    out = xr.concat([parts[i] for i in order], dim=key, join="outer", coords="different", compat="equals",
                    combine_attrs="drop")
    out = out.assign_coords({key: (key, coord), "case": (key, [cases[i] for i in order]),
                             "label": (key, [labels[i] for i in order])})
    units = parts[0]
    for name in units.data_vars:
        if "units" in units[name].attrs:
            out[name].attrs["units"] = units[name].attrs["units"]
    for name in RATE_KEYS[:2] + ("member_discharge_rate",):
        out[name].attrs["units"] = "1/sqrt(d/g)"
    for name in ("stagnant_angle", "stagnant_angle_se", "stagnant_angle_left", "stagnant_angle_right",
                 "member_stagnant_angle"):
        out[name].attrs["units"] = "deg"
    for name in ("stagnant_foot", "stagnant_foot_se", "member_stagnant_foot"):
        out[name].attrs["units"] = "d"
    out.attrs = {"key": key, "base": entry["base"], "base_case": entry["base_case"], "study": str(path),
                 "skipped": skipped}
    return out


def load_sweeps(path: os.PathLike | str) -> dict[str, xr.Dataset]:
    """Every sweep of a study folder: {key: load_sweep(path, key)}."""
    return {k: load_sweep(path, k) for k in sweep_keys(path)}
