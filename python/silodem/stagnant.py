# Owns: the stagnant zones' angle of a flat-bottomed silo, measured on a |v| field: where |v| falls below
# STAGNANT_SPEED in each row, on each side, and the angle to the horizontal of the line fitted through it.
# Not here: drawing it (figures/sweeps.py), reading fields (data.py, fields_h5.py), a hopper's walls.
"""The stagnant zones' angle (docs/ANALYSIS.md "Rolling resistance").

    from silodem.stagnant import stagnant_angles
    run = silodem.load_run("runs/rolling/D14-H50/merged")
    a = stagnant_angles(run)       # a.angle, a.angle_se, a.left.angle, a.right.angle, a.members

On each side of the orifice, in each row of bins at y >= 0, walking outward from the centre column x = 0, the
boundary is where |v| first falls below STAGNANT_SPEED: between the last bin at or above it and the first below,
placed by linear interpolation in log|v| (a speed that decays exponentially into the zone puts it exactly). A
row counts when that first slow bin lies inside the silo, short of the wall's own bin (|x| <= W/2 - w); the
rows counted are the contiguous run from the lowest one up (the zone attached to the base's corner; above it
the pile flows down to the wall). The boundary x_b(y) is fitted by least squares with a line, and its angle to the
horizontal is atan2(1, +-dx_b/dy) (90 degrees: a vertical boundary; above 90: leaning over the orifice), and
its foot is the line's |x| at y = 0 (where the zone meets the base; the orifice edge is at D/2). The two sides are
measured apart; their means are `angle` and `foot`. With fewer than MIN_ROWS rows a side has neither (NaN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# [sqrt(g d)] a bin slower than this is stagnant. The flowing bins of a draining D >= 10 silo move at 0.2-5, the
# corners of a flat base creep at 2e-4-0.05 (measured at D = 10, H = 50, docs/ANALYSIS.md "Wedge hoppers"; the
# rolling sweep's corners at D = 14 creep as slowly), so any threshold between the two finds the same bins.
STAGNANT_SPEED = 0.1
MIN_ROWS = 3  # rows a side needs for a line with a residual


@dataclass(frozen=True)
class Side:
    """One side's boundary: its points (x_b, y), the fitted line x = intercept + slope y, the angle [deg] and the
    foot (|intercept| [d], the line's distance from the centre at the base)."""

    x: np.ndarray
    y: np.ndarray
    intercept: float
    slope: float
    angle: float

    @property
    def foot(self) -> float:
        return abs(self.intercept)


def _crossing(speeds: np.ndarray, xs: np.ndarray, half_width: float, bin_width: float, threshold: float):
    """The boundary's x in one row walked outward (xs: |x| ascending from the centre column), or None."""
    slow = np.flatnonzero(np.isfinite(speeds) & (speeds < threshold))
    if slow.size == 0 or slow[0] == 0:
        return None
    i = int(slow[0])
    v_fast, v_slow = speeds[i - 1], speeds[i]
    if not np.isfinite(v_fast) or abs(xs[i]) > half_width - bin_width + 1e-9:
        return None
    if v_slow <= 0.0:
        return float(xs[i - 1] + 0.5 * (xs[i] - xs[i - 1]))
    t = (math.log(threshold) - math.log(v_fast)) / (math.log(v_slow) - math.log(v_fast))
    return float(xs[i - 1] + t * (xs[i] - xs[i - 1]))


def side_boundary(v: np.ndarray, x: np.ndarray, y: np.ndarray, sign: int, half_width: float,
                  threshold: float = STAGNANT_SPEED) -> Side:
    """One side's boundary and angle. v: |v| on (y, x) bins centred at x, y; sign +1 the right side (x >= 0),
    -1 the left; half_width: W/2 (the wall's x)."""
    bin_width = float(np.median(np.diff(x))) if x.size > 1 else 1.0
    cols = np.flatnonzero(sign * x >= -1e-9)
    cols = cols[np.argsort(sign * x[cols])]
    bx, by = [], []
    for r in np.flatnonzero(y >= 0.0)[np.argsort(y[y >= 0.0])]:
        xb = _crossing(v[r, cols], x[cols], half_width, bin_width, threshold)
        if xb is None:
            if bx:
                break  # the end of the run of rows attached to the base
            continue
        bx.append(xb)
        by.append(float(y[r]))
    bx_arr, by_arr = np.asarray(bx), np.asarray(by)
    if bx_arr.size < MIN_ROWS:
        return Side(bx_arr, by_arr, math.nan, math.nan, math.nan)
    slope, intercept = np.polyfit(by_arr, bx_arr, 1)
    return Side(bx_arr, by_arr, float(intercept), float(slope), math.degrees(math.atan2(1.0, sign * slope)))


@dataclass(frozen=True)
class Angles:
    """Both sides of one field; angle, foot: the two sides' means [deg], [d]; angle_se, foot_se: sd / sqrt(n) of
    the n members' own means (NaN without two members); member_angles, member_feet: each member's (NaN where a side
    has none)."""

    left: Side
    right: Side
    angle: float
    angle_se: float
    member_angles: np.ndarray
    foot: float
    foot_se: float
    member_feet: np.ndarray

    @property
    def members(self) -> int:
        return int(np.isfinite(self.member_angles).sum())


def field_angles(v: np.ndarray, x: np.ndarray, y: np.ndarray, half_width: float,
                 threshold: float = STAGNANT_SPEED) -> tuple[Side, Side]:
    """(left, right) of one |v| field on (y, x)."""
    return (side_boundary(v, x, y, -1, half_width, threshold), side_boundary(v, x, y, +1, half_width, threshold))


def _se(values: np.ndarray) -> float:
    ok = values[np.isfinite(values)]
    return float(np.std(ok, ddof=1) / math.sqrt(ok.size)) if ok.size > 1 else math.nan


def stagnant_angles(run, threshold: float = STAGNANT_SPEED) -> Angles:
    """The angles of a run's mean |v| (run.fields["v"]) and, for a merge, the standard error over its members'
    own |v| fields (run.members["v"]). The wall's x is the fields' `width` attribute over 2."""
    v = run.fields["v"]
    x, y = v["x"].values.astype(float), v["y"].values.astype(float)
    half_width = 0.5 * float(run.fields.attrs["width"])
    left, right = field_angles(v.values.astype(float), x, y, half_width, threshold)
    per_member = []
    if run.members is not None and "v" in run.members:
        mv = run.members["v"].transpose("member", "y", "x").values.astype(float)
        per_member = [field_angles(m, x, y, half_width, threshold) for m in mv]
    angles = np.array([0.5 * (a.angle + b.angle) for a, b in per_member])
    feet = np.array([0.5 * (a.foot + b.foot) for a, b in per_member])
    return Angles(left, right, 0.5 * (left.angle + right.angle), _se(angles), angles,
                  0.5 * (left.foot + right.foot), _se(feet), feet)
