"""The city map: axis-aligned rectangular buildings on the ENU ground plane (paper 5.3.1)."""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def rectangle_distance2(x, y, rectangles, k):
    """Squared horizontal distance from (x, y) to rectangle k of ``rectangles`` (K, 4) [m^2]; 0 inside."""
    dx = max(max(rectangles[k, 0] - x, x - rectangles[k, 1]), 0.0)
    dy = max(max(rectangles[k, 2] - y, y - rectangles[k, 3]), 0.0)
    return dx * dx + dy * dy


@numba.njit(cache=True, inline="always")
def vertex_distance2(x, y, rectangles, k):
    """Squared distance from (x, y) to the closest vertex of rectangle k (the paper's d = |xi - nu_k|)."""
    best = np.inf
    for i in range(2):
        for j in range(2, 4):
            dx, dy = x - rectangles[k, i], y - rectangles[k, j]
            best = min(best, dx * dx + dy * dy)
    return best


@numba.njit(cache=True)
def _distances(xy, rectangles, vertex):
    out = np.empty((xy.shape[0], rectangles.shape[0]))
    for p in range(xy.shape[0]):
        for k in range(rectangles.shape[0]):
            d2 = vertex_distance2(xy[p, 0], xy[p, 1], rectangles, k) if vertex else \
                rectangle_distance2(xy[p, 0], xy[p, 1], rectangles, k)
            out[p, k] = np.sqrt(d2)
    return out


@dataclass(frozen=True)
class City:
    """Buildings as rows [x_min, x_max, y_min, y_max] with heights, plus the map bounds."""

    rectangles: np.ndarray  # (K, 4) [m]
    heights: np.ndarray     # (K,) [m]
    names: tuple[str, ...]
    bounds: np.ndarray      # [x_min, x_max, y_min, y_max] [m]

    def __post_init__(self) -> None:
        # contiguous floats once, as the compiled distances and flight rules take them
        object.__setattr__(self, "rectangles", np.ascontiguousarray(self.rectangles, dtype=float).reshape(-1, 4))
        object.__setattr__(self, "heights", np.ascontiguousarray(self.heights, dtype=float))

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """True horizontal point-to-rectangle distance, shape (..., K) [m]; 0 inside a building."""
        return self._distances(xy, vertex=False)

    def vertex_distance(self, xy: np.ndarray) -> np.ndarray:
        """The paper's distance d = |xi - nu_k| to the closest vertex nu_k of each rectangle, (..., K)."""
        return self._distances(xy, vertex=True)

    def _distances(self, xy: np.ndarray, vertex: bool) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        points = np.ascontiguousarray(xy.reshape(-1, 2))
        return _distances(points, self.rectangles, vertex).reshape(xy.shape[:-1] + (len(self.rectangles),))

    def clearance(self, position: np.ndarray) -> np.ndarray:
        """Horizontal distance to the nearest building that reaches above the point's altitude, (...,)."""
        if len(self.heights) == 0:
            return np.full(position.shape[:-1], np.inf)
        d = self.distance(position[..., :2])
        below = position[..., 2:3] >= self.heights
        return np.where(below, np.inf, d).min(axis=-1)

    def segment_clearance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Horizontal distance from each straight leg a[i] -> b[i] (points (S, 3)) to each building that
        reaches above the leg's lower end (inf for the others), (S, K) [m]; 0 where the leg crosses it."""
        r = self.rectangles[None, :, :]                               # (1, K, 4)
        pa, pb = a[:, None, :2], b[:, None, :2]                       # (S, 1, 2)
        ends = np.minimum(self.distance(a[:, :2]), self.distance(b[:, :2]))   # (S, K)
        corners = np.stack([r[..., [0, 2]], r[..., [1, 2]], r[..., [1, 3]], r[..., [0, 3]]], axis=-2)  # (1, K, 4, 2)
        d = (pb - pa)[:, :, None, :]                                  # (S, 1, 1, 2)
        length2 = np.maximum((d**2).sum(-1), 1e-12)
        u = np.clip(((corners - pa[:, :, None, :]) * d).sum(-1) / length2, 0.0, 1.0)
        nearest = pa[:, :, None, :] + u[..., None] * d
        to_corner = np.linalg.norm(corners - nearest, axis=-1).min(axis=-1)  # (S, K)
        # Liang-Barsky: does the leg cross the rectangle?
        lo, hi = np.zeros(ends.shape), np.ones(ends.shape)
        crosses = np.ones(ends.shape, dtype=bool)
        for axis, (low, high) in enumerate(((0, 1), (2, 3))):
            p0, dp = pa[..., axis], (pb - pa)[..., axis]
            still = np.abs(dp) < 1e-12
            crosses &= ~still | ((p0 >= r[..., low]) & (p0 <= r[..., high]))
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = (r[..., low] - p0) / dp, (r[..., high] - p0) / dp
            lo = np.where(still, lo, np.maximum(lo, np.minimum(t1, t2)))
            hi = np.where(still, hi, np.minimum(hi, np.maximum(t1, t2)))
        crosses &= lo <= hi
        dist = np.where(crosses, 0.0, np.minimum(ends, to_corner))
        above = np.minimum(a[:, 2], b[:, 2])[:, None] >= self.heights
        return np.where(above, np.inf, dist)

    def inside_bounds(self, xy: np.ndarray) -> np.ndarray:
        b = self.bounds
        return (xy[..., 0] >= b[0]) & (xy[..., 0] <= b[1]) & (xy[..., 1] >= b[2]) & (xy[..., 1] <= b[3])
