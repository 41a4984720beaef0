"""The exceptions the loaders raise. Every one names the file and what is wrong with it.

    SilodemDataError            base class (catch this one); .path (the file or folder), .reason (text)
    +-- MissingFileError        a file or folder that must be there is not (also a FileNotFoundError)
    +-- CorruptFileError        the file is there but cannot be read: truncated, not HDF5/JSON/TOML/CSV,
    |                           a missing attribute, dataset or column, a wrong shape
    +-- UnknownFormatError      the file declares a `format` version this package does not read
    OutputWriteError            an output (figure, CSV, report) that could not be written: a full disk (an OSError)

str(error) is "<path>: <reason>". run_command(prog, act): the exit status every command of the package gives them.
"""

from __future__ import annotations

import os
import sys
from typing import Callable


class SilodemDataError(Exception):
    """A silodem output file or folder that cannot be loaded. `path` names it, `reason` says why."""

    def __init__(self, path: os.PathLike | str, reason: str):
        self.path = os.fspath(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


class MissingFileError(SilodemDataError, FileNotFoundError):
    """A file or folder the layout requires is absent."""

    def __init__(self, path: os.PathLike | str, reason: str = "missing"):
        SilodemDataError.__init__(self, path, reason)

    def __str__(self) -> str:  # FileNotFoundError would otherwise print its errno form
        return f"{self.path}: {self.reason}"


class CorruptFileError(SilodemDataError):
    """The file exists but is truncated, of the wrong kind, or lacks something the format requires."""


class UnknownFormatError(SilodemDataError):
    """The file's `format` attribute names a version this package does not know."""

    def __init__(self, path: os.PathLike | str, found: str, known: tuple[str, ...]):
        self.found = found
        self.known = known
        super().__init__(path, f"unknown format {found!r} (this package reads {', '.join(known)})")


class OutputWriteError(OSError):
    """An output file that could not be written (a full disk, a read-only folder): `path` names it; nothing
    half-written is left (write_atomic removed its temporary file)."""

    def __init__(self, path: os.PathLike | str, reason: str):
        self.path = os.fspath(path)
        self.reason = reason
        super().__init__(f"{self.path}: cannot write: {reason}")

    def __str__(self) -> str:
        return f"{self.path}: cannot write: {self.reason}"


def run_command(prog: str, act: Callable[[], int]) -> int:
    """act()'s exit status; 2 when it raises SilodemDataError (a folder it cannot read), 1 for OutputWriteError
    (an output it cannot write), the error on stderr as "<prog>: <path>: <reason>"."""
    try:
        return act()
    except SilodemDataError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    except OutputWriteError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 1
