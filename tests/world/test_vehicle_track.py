"""A vehicle track's position at any time: np.interp of its columns, value for value."""

from __future__ import annotations

import numpy as np

from cslam_sim.world.vehicles import VehicleTrack


def _track(n: int = 5000) -> VehicleTrack:
    rng = np.random.default_rng(0)
    t = 0.25 + np.cumsum(rng.uniform(0.3, 1.7, n))  # uneven steps: no exact reciprocals
    true = np.column_stack([np.cumsum(rng.normal(0, 1, n)) * 0.37,
                            1e3 * np.cumsum(rng.normal(0, 1, n)), rng.normal(size=n)])
    true[100:103, 0] = 7.0  # a stretch at rest
    return VehicleTrack("a", t, true, rng.uniform(10, 200, n), true.copy(), np.zeros((n, 3, 3)))


def _interp(track: VehicleTrack, t: float) -> np.ndarray:
    return np.array([np.interp(t, track.t_s, track.true[:, 0]),
                     np.interp(t, track.t_s, track.true[:, 1]),
                     -np.interp(t, track.t_s, track.depth_m)])


def test_position_is_np_interp_of_each_column_bit_for_bit() -> None:
    track = _track()
    rng = np.random.default_rng(1)
    t = track.t_s
    times = np.concatenate([rng.uniform(t[0] - 5, t[-1] + 5, 20_000), t, np.nextafter(t, -np.inf),
                            np.nextafter(t, np.inf), [t[0], t[-1], -1e12, 1e12, np.inf, -np.inf]])
    for q in times:
        np.testing.assert_array_equal(track.position(q), _interp(track, q))
    assert np.isnan(track.position(np.nan)).all()
    assert track.position(t[0] - 100)[0] == track.true[0, 0]  # held at the ends
    assert track.position(t[-1] + 100)[1] == track.true[-1, 1]
