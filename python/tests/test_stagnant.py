# Owns: tests of silodem.stagnant (the stagnant zones' angle) on synthetic |v| fields whose boundary is a known line:
# exact where log|v| is linear across it, within a bin's quantisation for a step, NaN without a zone, the members'
# standard error. Not here: the angle in a sweep and its figure (test_sweeps.py).
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

from silodem.stagnant import MIN_ROWS, STAGNANT_SPEED, field_angles, stagnant_angles

W = 40.0
X = np.arange(-20.0, 20.0 + 0.5, 1.0)  # bin centres as the analysis grid has them (w = 1, W = 40)
Y = np.arange(-5.0, 50.0 + 0.5, 1.0)   # from the exit region below the base to the pile top


def boundary(y, angle_deg: float, x0: float) -> np.ndarray:
    """|x| of a boundary line leaving the base at |x| = x0 with the given angle to the horizontal."""
    return x0 + y / math.tan(math.radians(angle_deg))


def exponential_field(left: float, right: float, x0: float = 9.0, decay: float = 2.0,
                      x0_right: float | None = None) -> np.ndarray:
    """|v| = STAGNANT_SPEED exp((x_b(y) - |x|) / decay): log|v| linear across the boundary, which is where |v| is
    the threshold, on each side its own angle (and foot: x0, x0_right)."""
    xx, yy = np.meshgrid(X, Y)
    xb = np.where(xx < 0, boundary(yy, left, x0), boundary(yy, right, x0 if x0_right is None else x0_right))
    return np.minimum(STAGNANT_SPEED * np.exp((xb - np.abs(xx)) / decay), 5.0)


def step_field(angle: float, x0: float = 7.0) -> np.ndarray:
    """|v| = 1 inside the boundary, 1e-3 beyond it (bins whose centre lies beyond the line), both sides alike."""
    xx, yy = np.meshgrid(X, Y)
    return np.where(np.abs(xx) > boundary(yy, angle, x0), 1e-3, 1.0)


def test_a_boundary_where_log_v_is_linear_gives_its_angle_exactly():
    left, right = field_angles(exponential_field(50.0, 62.0), X, Y, W / 2)
    assert left.angle == pytest.approx(50.0, abs=1e-9)
    assert right.angle == pytest.approx(62.0, abs=1e-9)
    # The points are on the line, from the base (y = 0) up to the last row whose boundary is short of the wall's bin.
    np.testing.assert_allclose(right.x, boundary(right.y, 62.0, 9.0), atol=1e-9)
    np.testing.assert_allclose(-left.x, boundary(left.y, 50.0, 9.0), atol=1e-9)
    assert left.y[0] == 0.0 and right.y[0] == 0.0
    assert left.y[-1] == math.floor((W / 2 - 1 - 9.0) * math.tan(math.radians(50.0)))
    assert left.slope < 0 < right.slope


def test_a_step_field_gives_its_angle_within_the_bins_quantisation():
    for angle in (35.0, 55.0, 70.0):
        left, right = field_angles(step_field(angle), X, Y, W / 2)
        assert left.angle == pytest.approx(angle, abs=1.5), angle
        assert right.angle == pytest.approx(angle, abs=1.5), angle


def test_a_slow_bin_in_the_flow_above_the_zone_is_not_part_of_it():
    v = exponential_field(50.0, 50.0)
    v[np.searchsorted(Y, 40.0), np.searchsorted(X, 3.0)] = 1e-3  # a lone slow bin high in the flowing pile
    left, right = field_angles(v, X, Y, W / 2)
    assert right.angle == pytest.approx(50.0, abs=1e-9) and left.angle == pytest.approx(50.0, abs=1e-9)
    assert right.y.max() < 40.0


def test_no_zone_or_too_few_rows_have_no_angle():
    flowing = np.ones((Y.size, X.size))
    left, right = field_angles(flowing, X, Y, W / 2)
    assert math.isnan(left.angle) and math.isnan(right.angle) and left.x.size == 0
    # A zone only MIN_ROWS - 1 rows high: its corner reaches the wall's bin above that.
    shallow = step_field(math.degrees(math.atan((MIN_ROWS - 1.5) / 12.0)), x0=7.0)
    left, right = field_angles(shallow, X, Y, W / 2)
    assert 0 < right.x.size < MIN_ROWS and math.isnan(right.angle)
    # A stopped silo (the centre column itself below the threshold) has no boundary either.
    assert math.isnan(field_angles(np.full((Y.size, X.size), 1e-3), X, Y, W / 2)[0].angle)


def _run(merged: np.ndarray, members: list[np.ndarray]):
    coords = {"y": Y, "x": X}
    fields = xr.Dataset({"v": (("y", "x"), merged)}, coords=coords, attrs={"width": W})
    mem = xr.Dataset({"v": (("member", "y", "x"), np.stack(members))}, coords=coords)
    return SimpleNamespace(fields=fields, members=mem)


def test_the_members_own_fields_give_the_standard_error():
    member_angles = [46.0, 50.0, 52.0, 56.0]  # each member's two sides at its own angle
    a = stagnant_angles(_run(exponential_field(49.0, 53.0), [exponential_field(m, m) for m in member_angles]))
    assert a.angle == pytest.approx(51.0, abs=1e-9)  # the merged field's, the two sides' mean
    np.testing.assert_allclose(a.member_angles, member_angles, atol=1e-9)
    assert a.angle_se == pytest.approx(np.std(member_angles, ddof=1) / 2.0, rel=1e-9)
    assert a.members == 4
    one = stagnant_angles(SimpleNamespace(fields=_run(exponential_field(49.0, 53.0), [step_field(50.0)]).fields,
                                          members=None))
    assert math.isnan(one.angle_se) and one.members == 0


def test_the_foot_is_where_each_line_meets_the_base():
    v = exponential_field(50.0, 62.0, x0=9.0, x0_right=12.0)  # the right side's zone starts further out
    left, right = field_angles(v, X, Y, W / 2)
    assert left.foot == pytest.approx(9.0, abs=1e-9) and right.foot == pytest.approx(12.0, abs=1e-9)
    feet = [8.0, 10.0, 11.0]  # each member's mean of its two sides, f - 1 and f + 1
    a = stagnant_angles(_run(v, [exponential_field(55.0, 55.0, x0=f - 1.0, x0_right=f + 1.0) for f in feet]))
    assert a.foot == pytest.approx(10.5, abs=1e-9)
    np.testing.assert_allclose(a.member_feet, feet, atol=1e-9)
    assert a.foot_se == pytest.approx(np.std(feet, ddof=1) / math.sqrt(3), rel=1e-9)
