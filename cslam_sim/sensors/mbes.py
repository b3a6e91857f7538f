"""Multibeam echosounder simulation by vectorised ray casting.

Each ping casts ``beams`` rays across track, spread evenly over the swath, from the
**true** vehicle pose against the true world. A ray leaves the transducer at depth
``d_v`` with angle ``α`` from nadir (positive to port) and reaches the seabed where
``d_v + s·cos α = T(x(s), y(s))``. The first crossing is bracketed by marching along the
slant range ``s`` and refined by bisection, so steep terrain occludes correctly
(``cslam_sim.world.raycast.first_crossing``, shared with the imaging sonars). Objects and
walls on the seabed (``terrain.objects``, ``terrain.walls``) are intersected exactly
(``Scene.intersect``) and win where they are nearer, so a box returns its top and shadows
the seabed behind it.

Measurements are returned in the **vehicle frame**: ``(x_fwd, y_port, depth)`` with the
depth absolute (the vehicle's depth is known from its pressure sensor). Range noise is
Gaussian with a standard deviation proportional to range; beams beyond ``max_range_m``,
rays that leave the terrain or land in a no-data hole, and random dropouts return
nothing. Projecting the points with the *DR* pose is what puts navigation error into the
map. See docs/terrain.md for the world the beams see.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cslam_sim.sensors.base import SENSORS, MbesPing, World
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.world.raycast import Cols, first_crossing
from cslam_sim.world.terrain import Terrain

DepthFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


class Mbes:
    """Ray-casting MBES for one vehicle; draws from its own random stream."""

    def __init__(self, cfg: MbesConfig, world: World | DepthFn, rng: np.random.Generator,
                 march_steps: int = 16, refine_steps: int = 5) -> None:
        """``world`` is the true world (a ``World``: the march runs on its bare seabed and
        its objects and walls are intersected exactly) or, for an analytic seabed, a plain
        depth function ``depth(x, y)``."""
        self.cfg = cfg
        if isinstance(world, World):
            self.world: World | None = world
            self._seabed: DepthFn = world.seabed_depth
        else:
            self.world = None
            self._seabed = world
        self.rng = rng
        half = np.deg2rad(cfg.swath_deg) / 2.0
        self.angles = np.linspace(-half, half, cfg.beams)
        self.march_steps = march_steps
        self.refine_steps = refine_steps
        self._frac = np.linspace(0.0, 1.0, march_steps + 1)[1:]  # march sample fractions

    @property
    def rate_hz(self) -> float:
        return float(self.cfg.ping_rate_hz)

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> MbesPing:
        """The ``Sensor`` interface: one ping (see :meth:`ping`)."""
        return self.ping(pose, vehicle_depth_m)

    def measure_many(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> list[MbesPing]:
        """The ``Sensor`` batch interface: :meth:`pings`."""
        return self.pings(poses, vehicle_depths_m)

    def ping(self, pose: np.ndarray, vehicle_depth_m: float) -> np.ndarray:
        """One ping from true ``pose`` [x, y, yaw] at ``vehicle_depth_m``.

        Returns (K, 3) vehicle-frame points ``[x_fwd, y_port, depth]`` for the K beams
        that returned."""
        return self.pings(np.asarray(pose, dtype=float)[None, :], np.array([vehicle_depth_m]))[0]

    def pings(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> list[np.ndarray]:
        """Consecutive pings from the true ``poses`` (P, 3) at ``vehicle_depths_m`` (P,):
        one (K_p, 3) array per ping, as :meth:`ping` would return one at a time. The rays of
        all pings are cast together (one march and one bisection for the batch); the noise
        and dropouts are drawn ping by ping, in the same order as single pings draw them,
        so a batch gives the same points bit for bit."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        depths = np.asarray(vehicle_depths_m, dtype=float).reshape(-1)
        s = self.slant_ranges_many(poses, depths)  # (P, beams)
        cfg = self.cfg
        ok = np.isfinite(s) & (s <= cfg.max_range_m)
        noise = np.empty_like(s)
        for k in range(len(s)):  # this ping's draws, then the next ping's
            if cfg.dropout_prob > 0:
                ok[k] &= self.rng.random(s.shape[1]) >= cfg.dropout_prob
            noise[k] = self.rng.standard_normal(s.shape[1])
        noise *= cfg.range_noise_frac
        s_meas = s * (1.0 + noise)
        a = self.angles
        y_port = s_meas * np.sin(a)
        depth = depths[:, None] + s_meas * np.cos(a)
        pts = np.stack([np.zeros_like(y_port), y_port, depth], axis=2)  # (P, beams, 3)
        return [pts[k][ok[k]] for k in range(len(s))]

    def slant_ranges(self, pose: np.ndarray, vehicle_depth_m: float) -> np.ndarray:
        """Exact (noise-free) slant range of each beam to the first seabed (or object, or
        wall) crossing; NaN where there is none within ``max_range_m``, the ray leaves the
        terrain or it lands in a no-data hole."""
        return self.slant_ranges_many(np.asarray(pose, dtype=float)[None, :],
                                      np.array([vehicle_depth_m], dtype=float))[0]

    def slant_ranges_many(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> np.ndarray:
        """:meth:`slant_ranges` of P pings at once: (P, beams). Every ray's arithmetic is
        the single ping's, element by element (the pings only share the array passes)."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        depths = np.asarray(vehicle_depths_m, dtype=float).reshape(-1)
        n_pings, beams = len(poses), self.angles.size
        a = self.angles
        sin_a, cos_a = np.sin(a), np.cos(a)
        x, y = poses[:, 0].copy(), poses[:, 1].copy()
        # port direction of the vehicle in the world frame, ping by ping
        px = np.array([-np.sin(float(yaw)) for yaw in poses[:, 2]])
        py = np.array([np.cos(float(yaw)) for yaw in poses[:, 2]])
        seabed = self._seabed
        below = seabed(x, y)
        alt = np.where(np.isfinite(below), below - depths, np.nan)
        s_max = self.cfg.max_range_m
        ground = np.isfinite(alt) & (alt > 0)
        with np.errstate(invalid="ignore"):
            # march from a fraction of the flat-seabed range out to max range
            s_flat = alt[:, None] / np.maximum(cos_a, 1e-3)[None, :]
            s_hi = np.minimum(np.maximum(2.5 * s_flat, 0.3 * s_max), s_max)
        s_hi = np.where(ground[:, None], s_hi, s_max).ravel()  # (P * beams,)
        n = self.march_steps
        if self._frac.size != n:
            self._frac = np.linspace(0.0, 1.0, n + 1)[1:]
        s_grid = s_hi[None, :] * self._frac[:, None]  # (n, rays)
        # per ray: its ping's position, port direction and depth; its beam's angle
        ray_x, ray_y = np.repeat(x, beams), np.repeat(y, beams)
        ray_px, ray_py = np.repeat(px, beams), np.repeat(py, beams)
        ray_d = np.repeat(depths, beams)
        ray_sin, ray_cos = np.tile(sin_a, n_pings), np.tile(cos_a, n_pings)

        def gap(s: np.ndarray, cols: Cols) -> np.ndarray:
            """Seabed depth minus ray depth: > 0 while the ray is above the seabed."""
            sa = ray_sin[cols]
            xs = ray_x[cols] + s * sa * ray_px[cols]
            ys = ray_y[cols] + s * sa * ray_py[cols]
            return (seabed(xs.ravel(), ys.ravel()).reshape(s.shape)
                    - (ray_d[cols] + s * ray_cos[cols]))

        groups = np.repeat(np.arange(n_pings), beams) if n_pings > 1 else None
        bracket = None
        if isinstance(self.world, Terrain):  # the march as one compiled loop, same values
            bracket = self.world.bracket_straight_rays(
                (ray_x, ray_y, ray_px, ray_py, ray_d, ray_sin, ray_cos), s_grid, self.refine_steps)
        s, stop = first_crossing(gap, s_grid, self.refine_steps, groups=groups, bracket=bracket)
        if self.world is not None and self.world.has_objects:
            # objects and walls: exact entry points, kept where nearer than the seabed
            dirs = np.stack([ray_sin * ray_px, ray_sin * ray_py, ray_cos], axis=1)
            origins = np.stack([ray_x, ray_y, ray_d], axis=1)
            t_obj = self.world.object_range(origins, dirs, np.minimum(stop, s_max))
            s = np.where(t_obj < np.where(np.isfinite(s), s, np.inf), t_obj, s)
        return s.reshape(n_pings, beams)


@SENSORS.register("mbes", config=MbesConfig)
def build_mbes(cfg: MbesConfig, world: World, rng: np.random.Generator) -> Mbes:
    """``SENSORS`` factory of the multibeam echosounder."""
    return Mbes(cfg, world, rng)
