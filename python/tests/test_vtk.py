"""fields.vti (VTK ImageData beside fields.h5) reads back with Debian's VTK (python3-vtk9): one cell per
bin, every field named with its units, the values of fields.h5 bit for bit (NaN where untrusted)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

import vtk  # python3-vtk9 (.ci/install-deps); missing, this file fails rather than skipping
from vtk.util.numpy_support import vtk_to_numpy


def read_vti(path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


@pytest.mark.parametrize("which", ["run", "merged"])
def test_fields_vti_equals_fields_h5(which, tiny_run, tiny_study):
    d = tiny_run if which == "run" else tiny_study / "D8-H20" / "merged"
    img = read_vti(d / "fields.vti")
    with h5py.File(d / "fields.h5", "r") as f:
        x, y = f["x"][()], f["y"][()]
        nx, ny = x.size, y.size
        assert img.GetDimensions() == (nx + 1, ny + 1, 2)
        w = float(f.attrs["bin_width"])
        np.testing.assert_allclose(img.GetOrigin(), (x[0] - w / 2, y[0] - w / 2, 0), rtol=0, atol=1e-12)
        np.testing.assert_allclose(img.GetSpacing(), (w, w, w))
        cd = img.GetCellData()
        names = {cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())}
        for name, ds in f["fields"].items():
            units = ds.attrs["units"]
            units = units.decode() if isinstance(units, bytes) else units
            key = f"{name} [{units}]"
            assert key in names, key
            got = vtk_to_numpy(cd.GetArray(key)).reshape(ny, nx)
            np.testing.assert_array_equal(got, ds[()], err_msg=key)
        vel = vtk_to_numpy(cd.GetArray("velocity [sqrt(g d)]")).reshape(ny, nx, 3)
        np.testing.assert_array_equal(vel[..., 0], f["fields/vx"][()])
        np.testing.assert_array_equal(vel[..., 1], f["fields/vy"][()])
        assert np.all(vel[..., 2] == 0)
        # A cell's centre is the bin centre: cell (ix, iy) = (3, 2).
        cell = img.GetCell(2 * nx + 3)
        b = cell.GetBounds()
        assert ((b[0] + b[1]) / 2, (b[2] + b[3]) / 2) == pytest.approx((x[3], y[2]))
