"""Bad folders give the documented errors (silodem.errors), each naming the file and what is wrong."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

import silodem
from silodem import CorruptFileError, MissingFileError, SilodemDataError, UnknownFormatError
from conftest import python_env


@pytest.fixture
def run_copy(tiny_run, tmp_path) -> Path:
    d = tmp_path / "run"
    shutil.copytree(tiny_run, d)
    return d


def truncate(path: Path, keep: float = 0.5) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])


def test_hierarchy():
    for cls in (MissingFileError, CorruptFileError, UnknownFormatError):
        assert issubclass(cls, SilodemDataError)
    assert issubclass(MissingFileError, FileNotFoundError)
    e = CorruptFileError("/a/b.h5", "truncated")
    assert str(e) == "/a/b.h5: truncated" and e.path == "/a/b.h5" and e.reason == "truncated"
    assert str(MissingFileError("/x")) == "/x: missing"


def test_missing_folder(tmp_path):
    with pytest.raises(MissingFileError) as e:
        silodem.load_run(tmp_path / "nope")
    assert str(tmp_path / "nope") in str(e.value) and "missing" in str(e.value)
    with pytest.raises(MissingFileError):
        silodem.load_study(tmp_path / "nope")


def test_not_a_run_folder(tmp_path):
    with pytest.raises(MissingFileError) as e:
        silodem.load_run(tmp_path)
    assert e.value.path == str(tmp_path / "fields.h5")


def test_truncated_fields_h5(run_copy):
    truncate(run_copy / "fields.h5")
    with pytest.raises(CorruptFileError) as e:
        silodem.load_run(run_copy)
    assert e.value.path == str(run_copy / "fields.h5") and "truncated" in e.value.reason


def test_not_hdf5(run_copy):
    (run_copy / "fields.h5").write_text("hello")
    with pytest.raises(CorruptFileError, match="fields.h5: not a readable HDF5 file"):
        silodem.load_run(run_copy)


def test_unknown_format_version(run_copy):
    with h5py.File(run_copy / "fields.h5", "r+") as f:
        f.attrs["format"] = "silodem-fields-99"
    with pytest.raises(UnknownFormatError) as e:
        silodem.load_run(run_copy)
    assert e.value.found == "silodem-fields-99" and "silodem-fields-1" in str(e.value)
    assert e.value.path == str(run_copy / "fields.h5")


def test_no_format_attribute(run_copy):
    with h5py.File(run_copy / "fields.h5", "r+") as f:
        del f.attrs["format"]
    with pytest.raises(CorruptFileError, match="no root attribute 'format'"):
        silodem.load_run(run_copy)


def test_missing_dataset(run_copy):
    with h5py.File(run_copy / "fields.h5", "r+") as f:
        del f["fields/trusted"]
    with pytest.raises(CorruptFileError, match="no /fields/trusted"):
        silodem.load_run(run_copy)


def test_truncated_summary(run_copy):
    truncate(run_copy / "summary.json")
    with pytest.raises(CorruptFileError) as e:
        silodem.load_run(run_copy)
    assert e.value.path == str(run_copy / "summary.json") and "not valid JSON" in e.value.reason


def test_missing_summary(run_copy):
    (run_copy / "summary.json").unlink()
    with pytest.raises(MissingFileError) as e:
        silodem.load_run(run_copy)
    assert e.value.path == str(run_copy / "summary.json")


def test_truncated_csv(run_copy):
    p = run_copy / "tables" / "field.csv"
    truncate(p, 0.5)  # cut mid-line
    with pytest.raises(CorruptFileError) as e:
        silodem.load_run(run_copy)
    assert e.value.path == str(p) and "truncated" in e.value.reason
    # A complete last line but a short row is refused too.
    lines = (run_copy / "tables" / "centreline.csv").read_text().splitlines()
    p.write_text("\n".join([lines[0], lines[1], lines[2].rsplit(",", 3)[0]]) + "\n")
    with pytest.raises(CorruptFileError, match="line 3 has"):
        silodem.load_run(run_copy)


def test_corrupt_config(run_copy):
    (run_copy / "config.toml").write_text("[silo\nwidth = ")
    with pytest.raises(CorruptFileError, match="config.toml: not valid TOML"):
        silodem.load_run(run_copy)


def test_study_errors(tiny_study, tmp_path):
    s = tmp_path / "s"
    shutil.copytree(tiny_study, s, ignore=shutil.ignore_patterns("figures"))
    truncate(s / "study.json")
    with pytest.raises(CorruptFileError, match="study.json: not valid JSON"):
        silodem.load_study(s)
    shutil.copy(tiny_study / "study.json", s / "study.json")
    truncate(s / "D6-H20" / "merged" / "fields.h5")
    with pytest.raises(CorruptFileError) as e:
        silodem.load_study(s)
    assert e.value.path == str(s / "D6-H20" / "merged" / "fields.h5")
    # A folder without cases.
    with pytest.raises(MissingFileError, match="no merged cases"):
        silodem.load_study(tmp_path / "s" / "D6-H20" / "member-000")


def test_figures_command_on_a_bad_folder(tmp_path):
    p = subprocess.run([sys.executable, "-m", "silodem.figures", str(tmp_path / "nope")], capture_output=True,
                       text=True, env=python_env())
    assert p.returncode == 2, p.stderr
    assert str(tmp_path / "nope") in p.stderr and "missing" in p.stderr


def test_every_command_maps_the_errors_to_one_exit_status(tmp_path, capsys):
    # figures, clog_figures and report share errors.run_command: an unreadable folder 2, an unwritable output 1,
    # the message led by the command's name.
    from silodem import clog_figures, figures, report
    from silodem.errors import OutputWriteError, run_command

    for name, main in (("figures", figures.main), ("clog_figures", clog_figures.main), ("report", report.main)):
        assert main([str(tmp_path / "nope")]) == 2, name
        assert capsys.readouterr().err == f"{name}: {tmp_path / 'nope'}: missing (expected a silodem study folder)\n"

    def full_disk() -> int:
        raise OutputWriteError(tmp_path / "f.png", "No space left on device")

    assert run_command("figures", full_disk) == 1
    assert capsys.readouterr().err == f"figures: {tmp_path / 'f.png'}: cannot write: No space left on device\n"
    assert run_command("figures", lambda: 0) == 0
