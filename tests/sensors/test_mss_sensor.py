"""The mechanical scanning sonar: line timing against the MSS paper's Tables 1 and 3, the
Ping360's stepping, and echoes from walls and objects by incidence angle."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydantic import ValidationError

from cslam_sim.sensors import SENSORS
from cslam_sim.sensors.mss import (
    Mss,
    MssConfig,
    MssLine,
    beam_angle_rad,
    line_time_s,
    lines_per_scan,
    scan_time_s,
)

CENTRE = np.array([2.3, 1.3, 0.0])  # the tank's centre: walls 2 m east and west, 1 m north and south
DEPTH = 0.75


def test_line_time_follows_range_and_step() -> None:
    """2·d_max/c for the echo plus t0 plus t_step per gradian of step; the rate is its
    inverse."""
    base = MssConfig()
    assert line_time_s(base) == pytest.approx(2 * 3.0 / 1500 + 0.036 + 0.00975)
    far = MssConfig(max_range_m=30.0)
    assert line_time_s(far) - line_time_s(base) == pytest.approx(2 * 27.0 / 1500)
    coarse = MssConfig(step_deg=4.5)
    assert line_time_s(coarse) - line_time_s(base) == pytest.approx(4 * 0.00975)
    slow_water = MssConfig(sound_speed_mps=1450.0)
    assert line_time_s(slow_water) > line_time_s(base)
    assert Mss(far, None, np.random.default_rng(0)).rate_hz == pytest.approx(1 / line_time_s(far))  # type: ignore[arg-type]


@pytest.mark.parametrize(("setting", "range_m", "step_deg", "k", "table3_s", "short"), [
    ("A", 3.0, 0.9, 400, 20.0, 0.005),
    ("B", 20.0, 0.9, 400, 32.0, 0.095),
    ("C", 30.0, 4.5, 80, 10.0, 0.002),
])
def test_scan_time_is_within_10_percent_of_table_3(setting, range_m, step_deg, k, table3_s, short) -> None:
    """Table 1's k follows from the step, and the sonar's scan time from the line time: A
    and C hold by construction of t0 and t_step, B comes out 9.5 % short of 32 s."""
    cfg = MssConfig(max_range_m=range_m, step_deg=step_deg)
    assert lines_per_scan(cfg) == k
    t = scan_time_s(cfg)
    assert abs(t - table3_s) / table3_s < 0.10
    assert (table3_s - t) / table3_s == pytest.approx(short, abs=0.002)


def test_head_goes_round_a_full_circle_and_back_and_forth_over_a_sector() -> None:
    full = MssConfig()
    g = np.rad2deg(beam_angle_rad(full, np.arange(801)))
    assert np.allclose(np.diff(np.unwrap(np.deg2rad(g))), np.deg2rad(0.9))  # always onwards
    assert g[0] == g[400] == g[800] == 0.0
    sector = MssConfig(gamma_min_deg=-45, gamma_max_deg=45, step_deg=15)
    g = np.rad2deg(beam_angle_rad(sector, np.arange(14)))
    assert np.allclose(g, [-45, -30, -15, 0, 15, 30, 45, 30, 15, 0, -15, -30, -45, -30])
    assert lines_per_scan(sector) == 6


def test_sector_and_ranges_are_validated() -> None:
    for bad in ({"gamma_min_deg": 10, "gamma_max_deg": 10}, {"gamma_max_deg": 400},
                {"step_deg": 30, "gamma_max_deg": 20}, {"min_range_m": 3.0}):
        with pytest.raises(ValidationError):
            MssConfig(**bad)


def _ideal(cfg: MssConfig, terrain) -> Mss:
    return Mss(cfg, terrain, np.random.default_rng(0))


def test_wall_echo_sits_at_the_wall_range(mss_pool) -> None:
    """From the tank's centre the beam meets the east and west walls 2 m away and the
    north and south walls 1 m away (their inner faces); a wall filling the beam head-on
    returns about its backscatter (0.9), spread over the bins its beam's rays hit."""
    terrain, _, cfg = mss_pool
    sonar = _ideal(cfg, terrain)
    gammas = np.deg2rad([0.0, 90.0, 180.0, -90.0])
    echo = sonar.echo(np.tile(CENTRE, (4, 1)), np.full(4, DEPTH), gammas)
    r = (np.arange(cfg.bins) + 0.5) * sonar.bin_m
    for row, expect in zip(echo, [2.0, 1.0, 2.0, 1.0], strict=True):
        first = r[np.flatnonzero(row > 1e-3)[0]]
        assert abs(first - expect) <= sonar.bin_m
        centroid = (row * r).sum() / row.sum()
        assert expect < centroid < expect * 1.02 + sonar.bin_m  # the vertical fan's slant paths
        assert row.sum() == pytest.approx(0.9, abs=0.02)


def test_oblique_wall_echo_falls_with_incidence_and_objects_return(mss_pool) -> None:
    """The east wall seen 20 degrees off its normal returns cos^2(20°) of the head-on
    echo (Lambert); the standing pillar at (2.9, 2.15) returns at its near face, before
    the wall behind it (which it shadows)."""
    terrain, _, cfg = mss_pool
    sonar = _ideal(cfg, terrain)
    head_on, oblique = sonar.echo(np.tile(CENTRE, (2, 1)), np.full(2, DEPTH), np.deg2rad([0.0, 20.0]))
    # from the centre, 20 deg hits the east wall 2.13 m away at 20 deg incidence
    assert oblique.sum() / head_on.sum() == pytest.approx(np.cos(np.deg2rad(20.0)) ** 2, rel=0.03)
    pillar = np.array([2.9, 2.15])
    to = pillar - CENTRE[:2]
    row = sonar.echo(CENTRE[None], np.array([DEPTH]), np.array([np.arctan2(to[1], to[0])]))[0]
    r = (np.arange(cfg.bins) + 0.5) * sonar.bin_m
    first = r[np.flatnonzero(row > 1e-3)[0]]
    assert abs(first - (np.hypot(*to) - 0.1)) <= 2 * sonar.bin_m
    assert row[r > np.hypot(*to) + 0.2].sum() < 0.05 * row.sum()  # the wall behind is in its shadow


def test_lines_are_noisy_deterministic_and_carry_no_identities(mss_pool) -> None:
    """Same stream, same lines; a batch equals one line at a time; another stream gives
    other noise; intensities float32 in 0..1; a line is its index, angle, intensities and
    bin size, nothing about what was hit."""
    terrain, _, cfg = mss_pool
    poses = np.tile(CENTRE, (30, 1)) + np.linspace(0, 0.3, 30)[:, None] * np.array([1.0, 0.5, 0.2])
    depths = np.full(30, DEPTH)
    batch = SENSORS.get("mss")(cfg, terrain, np.random.default_rng(5)).measure_many(poses, depths)
    single = Mss(cfg, terrain, np.random.default_rng(5))
    one = [single.measure(p, DEPTH) for p in poses]
    other = Mss(cfg, terrain, np.random.default_rng(6)).measure_many(poses, depths)
    assert [a.index for a in one] == list(range(30)) and single.next_index == 30
    for a, b, c in zip(batch, one, other, strict=True):
        assert a.gamma_rad == b.gamma_rad and np.array_equal(a.intensity, b.intensity)
        assert not np.array_equal(a.intensity, c.intensity)
        assert a.intensity.dtype == np.float32 and a.intensity.min() >= 0 and a.intensity.max() <= 1
    assert [f.name for f in dataclasses.fields(MssLine)] == ["index", "gamma_rad", "intensity", "bin_m"]
    # the speckle and floor are there: a ping that hears only water still reads noise
    assert 0.005 < float(np.median(np.stack([a.intensity for a in batch]))) < 0.05


def test_min_range_blanks_the_near_bins(mss_pool) -> None:
    terrain, _, cfg = mss_pool
    blank = Mss(cfg.model_copy(update={"min_range_m": 0.5}), terrain, np.random.default_rng(1))
    line = blank.measure(CENTRE, DEPTH)
    assert np.all(line.intensity[: int(0.5 / blank.bin_m)] == 0) and line.intensity[40:].max() > 0
    assert blank.products == MssConfig.products == ("mss_scan",)
