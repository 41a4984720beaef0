# Owns: reading a fields.h5 (format silodem-fields-1) into xarray: the fields with their standard errors, the
# raw sums, a merge's per-member fields; every failure a SilodemDataError naming the file. Not here: folders (data.py).
"""read_fields_h5: (fields, accumulators, members) of a fields.h5 as xarray Datasets (silodem.data re-exports it)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .errors import CorruptFileError, MissingFileError, SilodemDataError, UnknownFormatError

FIELDS_FORMATS = ("silodem-fields-1",)
# Fields kept as they are where a bin is untrusted (every other field is NaN there).
_ALWAYS_DEFINED = ("n_samples", "trusted")


def _h5_attr(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.generic):
        return v.item()
    return v


class _H5Grid:
    """An open fields.h5 with its grid checked: the root attributes, the coordinates x, y, and var(), a gridded
    dataset as an array of the expected shape (CorruptFileError naming the file otherwise)."""

    def __init__(self, f, path: Path):
        self.f, self.path = f, path
        self.attrs = {k: _h5_attr(v) for k, v in f.attrs.items()}
        fmt = self.attrs.get("format")
        if fmt is None:
            raise CorruptFileError(path, "no root attribute 'format' (not a silodem fields.h5)")
        if fmt not in FIELDS_FORMATS:
            raise UnknownFormatError(path, str(fmt), FIELDS_FORMATS)
        for key in ("x", "y", "fields", "accumulators"):
            if key not in f:
                raise CorruptFileError(path, f"no /{key}")
        x = np.asarray(f["x"][()], dtype=float)
        y = np.asarray(f["y"][()], dtype=float)
        self.ny, self.nx = y.size, x.size
        if self.attrs.get("nx", self.nx) != self.nx or self.attrs.get("ny", self.ny) != self.ny:
            raise CorruptFileError(path, f"/x, /y have {self.nx}, {self.ny} bins, the attributes nx = "
                                         f"{self.attrs.get('nx')}, ny = {self.attrs.get('ny')}")
        self.coords = {
            "x": ("x", x, {"units": _h5_attr(f["x"].attrs.get("units", "d")), "long_name": "bin centre x"}),
            "y": ("y", y, {"units": _h5_attr(f["y"].attrs.get("units", "d")), "long_name": "bin centre y"}),
        }

    def var(self, ds, dims) -> np.ndarray:
        a = np.asarray(ds[()], dtype=float)
        want = tuple({"member": a.shape[0], "y": self.ny, "x": self.nx, "q": a.shape[-1]}[d] for d in dims)
        if a.shape != want:
            raise CorruptFileError(self.path, f"{ds.name} has shape {a.shape}, expected {want}")
        return a

    def dataset(self, data_vars: dict) -> xr.Dataset:
        return xr.Dataset(data_vars, coords=self.coords, attrs=self.attrs)


def _standard_error(g: _H5Grid, name: str) -> np.ndarray:
    """/fields_se/<name> of a merge (sd / sqrt(M) over the members' own fields, NaN where fewer than 2 members
    have the bin); all NaN for a file without /fields_se (a single run, or a merge written before it existed)."""
    if "fields_se" not in g.f:
        return np.full((g.ny, g.nx), np.nan)
    if name not in g.f["fields_se"]:
        raise CorruptFileError(g.path, f"/fields_se has no {name} (every field of /fields has its standard error)")
    return g.var(g.f["fields_se"][name], ("y", "x"))


def _fields(g: _H5Grid) -> xr.Dataset:
    data_vars = {}
    for name, ds in g.f["fields"].items():
        data_vars[name] = (("y", "x"), g.var(ds, ("y", "x")), {"units": _h5_attr(ds.attrs.get("units", ""))})
    if "trusted" not in data_vars:
        raise CorruptFileError(g.path, "no /fields/trusted")
    for name, (dims, _, var_attrs) in list(data_vars.items()):
        data_vars[f"{name}_se"] = (dims, _standard_error(g, name),
                                   dict(var_attrs, long_name=f"standard error of {name} over the members"))
    fields = g.dataset(data_vars)
    trusted = fields["trusted"] > 0
    for name in fields.data_vars:
        if name.removesuffix("_se") not in _ALWAYS_DEFINED:
            fields[name] = fields[name].where(trusted)
    return fields


def _accumulators(g: _H5Grid) -> xr.Dataset:
    acc_vars = {}
    for name, ds in g.f["accumulators"].items():
        dims = ("y", "x", "q") if ds.ndim == 3 else ("y", "x")
        acc_vars[name] = (dims, g.var(ds, dims))
    return g.dataset(acc_vars)


def _members(g: _H5Grid) -> xr.Dataset | None:
    if "members" not in g.f:
        return None
    mvars = {}
    for name, ds in g.f["members"].items():
        if ds.ndim == 1:
            mvars[name] = (("member",), np.asarray(ds[()], dtype=float))
        else:
            mvars[name] = (("member", "y", "x"), g.var(ds, ("member", "y", "x")))
    members = g.dataset(mvars)
    for name, units in (("v", "sqrt(g d)"), ("P", "rho g d"), ("gammadot", "sqrt(g/d)"), ("I", "1"),
                        ("phi", "1"), ("discharge_rate", "1/sqrt(d/g)")):
        if name in members:
            members[name].attrs["units"] = units
    return members


def read_fields_h5(path: os.PathLike | str) -> tuple[xr.Dataset, xr.Dataset, xr.Dataset | None]:
    """(fields, accumulators, members) of a fields.h5. fields: every /fields/<name> on dims (y, x), with its
    `units` attribute, NaN where the bin is untrusted (except n_samples and trusted), and beside it <name>_se,
    its standard error over a merge's members (/fields_se/<name>; same units; all NaN for a single run);
    coordinates x, y [d] (bin centres); the root attributes as Dataset attributes. accumulators: the raw sums,
    stream_quadrants on (y, x, q). members: /members/* of a merge on (member, y, x) and discharge_rate on
    (member), else None."""
    import h5py

    path = Path(path)
    if not path.exists():
        raise MissingFileError(path, "missing")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise CorruptFileError(path, f"not a readable HDF5 file (truncated or corrupt): {e}") from None
    try:
        with f:
            g = _H5Grid(f, path)
            fields, accumulators, members = _fields(g), _accumulators(g), _members(g)
    except SilodemDataError:
        raise
    except (OSError, KeyError, ValueError) as e:  # h5py raises these on a truncated dataset
        raise CorruptFileError(path, f"cannot be read (truncated or corrupt): {e}") from None
    return fields, accumulators, members
