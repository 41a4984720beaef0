"""The particle snapshots (snapshots.pvd, snapshots/snap-*.vtp: VTK PolyData, binary appended) and walls.vtp
read back with Debian's VTK (python3-vtk9) and hold the run's state: N grains in id order with the radii,
velocities, spins and flags of the final state (snapshot.csv), the walls of config.toml. Skipped without vtk."""

from __future__ import annotations

import json
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import REPO, run_silodem

vtk = pytest.importorskip("vtk")  # python3-vtk9
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

EVERY = 2500  # output.snapshot_every: 4 frames over silo_tiny's 10000 recorded steps, the last at the end


@pytest.fixture(scope="module")
def snapshot_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("snap") / "run"
    run_silodem("run", str(REPO / "configs" / "silo_tiny.toml"), "--set", f"output.snapshot_every={EVERY}",
                "--out", str(out))
    return out


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    assert r.GetErrorCode() == 0, path
    return r.GetOutput()


def point_array(poly, name):
    a = poly.GetPointData().GetArray(name)
    assert a is not None, f"no point array {name!r}"
    return vtk_to_numpy(a)


def frames(run):
    root = ET.parse(run / "snapshots.pvd").getroot()
    return [(float(d.get("timestep")), run / d.get("file")) for d in root.iter("DataSet")]


def test_frames_hold_the_run_state(snapshot_run):
    cfg = tomllib.loads((snapshot_run / "config.toml").read_text())
    summary = json.loads((snapshot_run / "summary.json").read_text())
    n = cfg["particles"]["count"]
    dmin, dmax = cfg["particles"]["diameter_min"], cfg["particles"]["diameter_max"]
    fr = frames(snapshot_run)
    assert len(fr) == summary["snapshots"] == 4
    times = [t for t, _ in fr]
    assert times == sorted(times) and times[0] > 0
    for t, path in fr:
        poly = read_vtp(path)
        assert poly.GetNumberOfPoints() == n
        assert poly.GetNumberOfVerts() == n and poly.GetNumberOfLines() == 0
        xyz = vtk_to_numpy(poly.GetPoints().GetData())
        assert xyz.dtype == np.float64 and xyz.shape == (n, 3) and np.all(xyz[:, 2] == 0)
        r = point_array(poly, "radius [d]")
        assert r.min() >= dmin / 2 and r.max() <= dmax / 2 and r.std() > 0
        v = point_array(poly, "velocity [sqrt(g d)]")
        assert v.shape == (n, 3) and np.all(v[:, 2] == 0) and np.abs(v[:, 1]).max() > 0
        w = point_array(poly, "angular_velocity [sqrt(g/d)]")
        assert w.shape == (n,) and np.all(np.isfinite(w)) and np.abs(w).max() > 0
        np.testing.assert_array_equal(point_array(poly, "id"), np.arange(n))
        assert set(np.unique(point_array(poly, "reinserted"))) <= {0, 1}
        assert poly.GetPointData().GetScalars().GetName() == "radius [d]"
        assert poly.GetPointData().GetVectors().GetName() == "velocity [sqrt(g d)]"
        fd = poly.GetFieldData()
        assert fd.GetArray("TimeValue").GetValue(0) == pytest.approx(t, rel=1e-6)
        step = fd.GetArray("step").GetValue(0)
        assert path.name == f"snap-{step:09d}.vtp"
    # The last frame is taken after the last step: the final state of snapshot.csv (8 significant digits,
    # storage order there, id order here: compared sorted by x).
    final_step = summary["fill_steps"] + summary["transient_steps"] + summary["steps"]
    last = read_vtp(fr[-1][1])
    assert last.GetFieldData().GetArray("step").GetValue(0) == final_step
    csv = np.genfromtxt(snapshot_run / "snapshot.csv", delimiter=",", names=True)
    assert csv.size == n
    xyz = vtk_to_numpy(last.GetPoints().GetData())
    mine = np.column_stack([xyz[:, 0], xyz[:, 1], point_array(last, "radius [d]"), point_array(last, "reinserted")])
    theirs = np.column_stack([csv["x"], csv["y"], csv["r"], csv["reinserted"]])
    mine, theirs = mine[np.argsort(mine[:, 0])], theirs[np.argsort(theirs[:, 0])]
    np.testing.assert_allclose(mine, theirs, rtol=1e-7, atol=1e-7)
    assert mine[:, 3].sum() > 0, "grains left through the orifice and came back in"


def test_walls_are_the_config_geometry(snapshot_run):
    cfg = tomllib.loads((snapshot_run / "config.toml").read_text())
    width, orifice = cfg["silo"]["width"], cfg["silo"]["orifice_width"]
    poly = read_vtp(snapshot_run / "walls.vtp")
    assert poly.GetNumberOfPoints() == 6 and poly.GetNumberOfLines() == 4 and poly.GetNumberOfVerts() == 0
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    top = pts[0, 1]
    np.testing.assert_array_equal(
        pts, [[-width / 2, top, 0], [-width / 2, 0, 0], [-orifice / 2, 0, 0], [orifice / 2, 0, 0],
              [width / 2, 0, 0], [width / 2, top, 0]])
    lines = poly.GetLines()
    ids = vtk.vtkIdList()
    segments = []
    lines.InitTraversal()
    while lines.GetNextCell(ids):
        segments.append(tuple(ids.GetId(k) for k in range(ids.GetNumberOfIds())))
    assert segments == [(0, 1), (1, 2), (3, 4), (4, 5)], "no segment spans the orifice gap (2, 3)"
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetCellData().GetArray("part")), [0, 1, 1, 0])
    assert poly.GetFieldData().GetArray("width [d]").GetValue(0) == width
    assert poly.GetFieldData().GetArray("orifice_width [d]").GetValue(0) == orifice
    y_max = max(vtk_to_numpy(read_vtp(p).GetPoints().GetData())[:, 1].max() for _, p in frames(snapshot_run))
    assert top > y_max, "the side walls reach above every grain of every frame"
