"""The time-optimal parameterisation of one rest-to-rest piece of a plan's path, with toppra.

The path is given by the plan's own samples: TCP positions (mm) and actuated coordinates
(j1, j2, phi = j2 + j3, degrees) at increasing TCP arc length s (mm). Both are fitted with a
cubic spline in s, and toppra finds the fastest traversal from rest to rest under
- each actuated coordinate's speed and acceleration limit: |q_i' sd| <= v_i, |q_i' sdd + q_i'' sd^2| <= a_i;
- the programmed V as the TCP speed cap: |p'| sd <= V(s);
- the TCP acceleration limit A, on its tangential part a_t = |p'| sdd + (p'.p''/|p'|) sd^2 and its
  normal (centripetal) part a_n = (|p' x p''|/|p'|) sd^2:
  "norm" (default): |(a_t, a_n)| <= A, approximated from outside by 2K half-planes
  |cos(th_k) a_t + sin(th_k) a_n| <= A (th_k = k pi / K): every acceleration the norm allows, the
  polygon allows too, and at most 1/cos(pi/2K) - 1 more (0.86 % for K = 12);
  "box": |a_x|, |a_y|, |a_z| <= A (looser: up to sqrt(3) A in norm).
Jerk is ignored and the constraints are enforced at the grid points only (toppra's collocation),
so the result is a lower bound of any traversal's time under these limits.
"""

import math

import numpy as np
from scipy.interpolate import CubicSpline

import toppra
import toppra.algorithm
from toppra.constraint import DiscretizationType, LinearConstraint

# Directions of the outer polygon around the TCP acceleration's disc.
NORM_DIRECTIONS = 12
# Grid spacing along the path (mm) and the number of grid points a piece may have.
GRID_MM = 0.05
GRID_MIN = 100
GRID_MAX = 60_000


class Limits:
    """The arm's limits the bound keeps (from the robot description's [motion] table)."""

    def __init__(self, speed_deg_s, accel_deg_s2, tcp_speed_mm_s, tcp_accel_mm_s2):
        self.speed = np.asarray(speed_deg_s, dtype=float)
        self.accel = np.asarray(accel_deg_s2, dtype=float)
        self.tcp_speed = float(tcp_speed_mm_s)
        self.tcp_accel = float(tcp_accel_mm_s2)


class _Precomputed(LinearConstraint):
    """A canonical linear constraint a u + b x + c = v, F v <= g, with x bounds, computed beforehand
    on the grid (toppra only asks for them at those grid points)."""

    def __init__(self, a, b, limit, xbound):
        super().__init__()
        self.discretization_type = DiscretizationType.Collocation
        self.identical = True
        m = a.shape[1]
        self.dof = m
        self._a = a
        self._b = b
        self._c = np.zeros_like(a)
        self._F = np.vstack((np.eye(m), -np.eye(m)))
        self._g = np.concatenate((limit, limit))
        self._xbound = xbound

    def get_dof(self):
        return self.dof

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        if len(gridpoints) != self._a.shape[0]:
            raise ValueError("the constraint was computed on another grid")
        return self._a, self._b, self._c, self._F, self._g, None, self._xbound


def _tcp_rows(dp, ddp, accel, model):
    """Rows (a, b) and limits of the TCP acceleration constraint at each grid point."""
    if model == "box":
        return dp, ddp, np.full(3, accel)
    speed = np.linalg.norm(dp, axis=1)
    safe = np.maximum(speed, 1e-12)
    along = np.einsum("ij,ij->i", dp, ddp) / safe
    across = np.linalg.norm(np.cross(dp, ddp), axis=1) / safe
    th = np.arange(NORM_DIRECTIONS) * math.pi / NORM_DIRECTIONS
    a = np.outer(speed, np.cos(th))
    b = np.outer(along, np.cos(th)) + np.outer(across, np.sin(th))
    return a, b, np.full(NORM_DIRECTIONS, accel)


def bound_time(s, tcp, act, vcap, limits, model="norm"):
    """The least time from rest to rest along the path sampled at arc lengths s (increasing),
    with TCP positions tcp (n, 3), actuated coordinates act (n, 3) and the TCP speed cap vcap (n,)
    at each sample. Returns (seconds, grid points), or (None, reason) when toppra fails."""
    length = float(s[-1] - s[0])
    n_grid = int(min(max(math.ceil(length / GRID_MM), GRID_MIN), GRID_MAX)) + 1
    grid = np.linspace(s[0], s[-1], n_grid)
    path = CubicSpline(s, np.hstack((act, tcp)), axis=0)
    d1 = path(grid, 1)
    d2 = path(grid, 2)
    dq, ddq = d1[:, :3], d2[:, :3]
    dp, ddp = d1[:, 3:], d2[:, 3:]
    ta, tb, tlim = _tcp_rows(dp, ddp, limits.tcp_accel, model)
    a = np.hstack((dq, ta))
    b = np.hstack((ddq, tb))
    limit = np.concatenate((limits.accel, tlim))
    # Speeds: x = sd^2 below (v_i / |q_i'|)^2 for each coordinate and (V / |p'|)^2 for the TCP.
    cap = np.interp(grid, s, vcap)
    with np.errstate(divide="ignore", over="ignore"):
        xmax = (cap / np.linalg.norm(dp, axis=1)) ** 2
        for i in range(3):
            xmax = np.minimum(xmax, (limits.speed[i] / np.abs(dq[:, i])) ** 2)
    xbound = np.column_stack((np.zeros(n_grid), np.minimum(xmax, 1e12)))
    constraint = _Precomputed(a, b, limit, xbound)
    geometric = toppra.SplineInterpolator(grid, grid)  # only its interval is used
    algo = toppra.algorithm.TOPPRA([constraint], geometric, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None or np.isnan(sd).any():
        return None, "toppra found no parameterisation"
    sd = np.maximum(sd, 0.0)
    ds = np.diff(grid)
    mean = sd[:-1] + sd[1:]
    if (mean <= 0).any():
        return None, "toppra stopped inside the path"
    # Constant sdd between grid points: each interval takes 2 ds / (sd_i + sd_i+1).
    return float(np.sum(2.0 * ds / mean)), n_grid
