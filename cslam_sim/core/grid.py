"""The ``Grid`` type: a square-celled raster in the local ENU frame (docs/outputs.md#frames-and-units).

``z[i, j]`` with row ``i`` increasing **northwards**; cell centre
``x = x0 + (j + 0.5)·r``, ``y = y0 + (i + 0.5)·r``; ``(x0, y0)`` is the south-west corner;
NaN marks no data. Values are depths, positive down, unless stated otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cslam_sim.core import compiled


@dataclass(frozen=True)
class Grid:
    """A georeferenced raster. ``z`` is (rows, cols) float32/float64, NaN = no data."""

    z: np.ndarray
    x0: float
    y0: float
    resolution_m: float

    def __post_init__(self) -> None:
        if self.z.ndim != 2:
            raise ValueError(f"Grid.z must be 2-D, got shape {self.z.shape}")
        if not self.resolution_m > 0:
            raise ValueError("Grid.resolution_m must be > 0")

    # -- geometry ---------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.z.shape[0]), int(self.z.shape[1]))

    @property
    def width_m(self) -> float:
        return self.z.shape[1] * self.resolution_m

    @property
    def height_m(self) -> float:
        return self.z.shape[0] * self.resolution_m

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the cell edges, metres."""
        return (self.x0, self.x0 + self.width_m, self.y0, self.y0 + self.height_m)

    def cell_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """1-D arrays of the cell-centre x (columns) and y (rows) coordinates."""
        r = self.resolution_m
        xs = self.x0 + (np.arange(self.z.shape[1]) + 0.5) * r
        ys = self.y0 + (np.arange(self.z.shape[0]) + 0.5) * r
        return xs, ys

    def xy_to_ij(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (row, col) indices of points, cell centres at integers."""
        r = self.resolution_m
        j = (np.asarray(x, dtype=float) - self.x0) / r - 0.5
        i = (np.asarray(y, dtype=float) - self.y0) / r - 0.5
        return i, j

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x_min, x_max, y_min, y_max = self.extent
        x = np.asarray(x)
        y = np.asarray(y)
        return (x >= x_min) & (x <= x_max) & (y >= y_min) & (y <= y_max)

    # -- sampling ---------------------------------------------------------------
    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear interpolation at points (vectorised). Outside the grid, or where a
        neighbouring cell is NaN, the result is NaN. Within half a cell of the edge the
        edge value is held (clamped). With numba loaded (``cslam_sim.core.compiled``) a
        compiled loop does the same arithmetic point by point: the same values."""
        x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        if x_arr.ndim and compiled.wanted(x_arr.size):
            out = np.empty(x_arr.shape)
            x_min, x_max, y_min, y_max = self.extent
            _sample_kernel(self.z, x_arr.ravel(), y_arr.ravel(), float(self.x0), float(self.y0),
                           float(self.resolution_m), x_min, x_max, y_min, y_max, out.reshape(-1))
            return out
        i, j = self.xy_to_ij(x, y)
        inside = self.contains(x, y)
        rows, cols = self.z.shape
        i = np.clip(i, 0.0, rows - 1.0)
        j = np.clip(j, 0.0, cols - 1.0)
        i0 = np.minimum(np.floor(i).astype(np.int64), max(rows - 2, 0))
        j0 = np.minimum(np.floor(j).astype(np.int64), max(cols - 2, 0))
        i1 = np.minimum(i0 + 1, rows - 1)
        j1 = np.minimum(j0 + 1, cols - 1)
        fi = i - i0
        fj = j - j0
        z = self.z
        out = (
            z[i0, j0] * (1 - fi) * (1 - fj)
            + z[i0, j1] * (1 - fi) * fj
            + z[i1, j0] * fi * (1 - fj)
            + z[i1, j1] * fi * fj
        )
        out = np.asarray(out, dtype=float)
        return np.where(inside, out, np.nan)

    def with_z(self, z: np.ndarray) -> Grid:
        """A new grid with the same georeferencing and other values."""
        return Grid(z=z, x0=self.x0, y0=self.y0, resolution_m=self.resolution_m)

    @property
    def valid(self) -> np.ndarray:
        """Boolean mask of cells holding data."""
        return np.isfinite(self.z)


def _sample_loop(z, x, y, x0, y0, r, x_min, x_max, y_min, y_max, out):
    """:meth:`Grid.sample` point by point (the same operations in the same order)."""
    rows, cols = z.shape
    i_top, j_top = max(rows - 2, 0), max(cols - 2, 0)
    for k in range(x.shape[0]):
        xk, yk = x[k], y[k]
        if not (xk >= x_min and xk <= x_max and yk >= y_min and yk <= y_max):
            out[k] = np.nan
            continue
        j = (xk - x0) / r - 0.5
        i = (yk - y0) / r - 0.5
        i = min(max(i, 0.0), rows - 1.0)
        j = min(max(j, 0.0), cols - 1.0)
        i0 = min(np.int64(np.floor(i)), i_top)
        j0 = min(np.int64(np.floor(j)), j_top)
        i1 = min(i0 + 1, rows - 1)
        j1 = min(j0 + 1, cols - 1)
        fi = i - i0
        fj = j - j0
        out[k] = (z[i0, j0] * (1 - fi) * (1 - fj) + z[i0, j1] * (1 - fi) * fj
                  + z[i1, j0] * fi * (1 - fj) + z[i1, j1] * fi * fj)


_sample_kernel = compiled.Kernel(_sample_loop)
