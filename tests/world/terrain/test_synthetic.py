"""Synthetic terrains: determinism, analytic forms, interpolation accuracy, the spectral
shape of the fBm, feature geometry and configuration errors."""

from __future__ import annotations

import itertools
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import uniform_filter

from cslam_sim.errors import ConfigError
from cslam_sim.world.terrain import TERRAINS, Terrain, build_terrain, parse_terrain_config

RANDOM_KINDS = ["fractal", "ripples", "reef", "seamount", "canyon"]
SMALL = {"extent_m": [600.0, 400.0], "resolution_m": 2.0}


def _build(kind: str, rng_seed: int = 1, **params: object) -> Terrain:
    return build_terrain({"kind": kind, **SMALL, **params}, np.random.default_rng(rng_seed))


def _points(t: Terrain, n: int, margin: float, seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    x_min, x_max, y_min, y_max = t.extent
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(x_min + margin, x_max - margin, n),
        rng.uniform(y_min + margin, y_max - margin, n),
    )


def test_registry_lists_every_kind() -> None:
    """All documented kinds are registered under their stable names."""
    for kind in [
        "plane",
        "sine",
        "fractal",
        "ripples",
        "reef",
        "seamount",
        "canyon",
        "mix",
        "grid",
    ]:
        assert kind in TERRAINS


@pytest.mark.parametrize("kind", RANDOM_KINDS)
def test_same_seed_identical_different_seed_differs(kind: str) -> None:
    """Same generator seed -> bit-identical depth; another seed -> a different seabed."""
    a, b, c = _build(kind, 3), _build(kind, 3), _build(kind, 4)
    assert np.array_equal(a.grid.z, b.grid.z)
    assert not np.allclose(a.grid.z, c.grid.z)


@pytest.mark.parametrize("kind", RANDOM_KINDS)
def test_config_seed_overrides_rng(kind: str) -> None:
    """``seed:`` makes the terrain independent of the scenario stream."""
    a = _build(kind, 1, seed=11)
    b = _build(kind, 2, seed=11)
    assert np.array_equal(a.grid.z, b.grid.z)


@pytest.mark.parametrize("kind", RANDOM_KINDS)
def test_depth_positive_and_grid_geometry(kind: str) -> None:
    """Depths are positive down, the lattice covers extent_m at resolution_m from (0, 0)."""
    t = _build(kind)
    assert t.name == kind and t.geo["crs"] == "local"
    assert t.grid.shape == (200, 300)
    assert t.extent == (0.0, 600.0, 0.0, 400.0)
    assert np.all(np.isfinite(t.grid.z)) and t.grid.z.min() > 0


def test_plane_matches_analytic_and_bilinear_is_exact() -> None:
    """A tilted plane: depth = mean + tan(slope)*(along-direction offset from the centre);
    bilinear sampling at off-grid points reproduces it to rounding error."""
    slope, direction = 3.0, 35.0
    t = _build("plane", slope_deg=slope, direction_deg=direction, mean_depth_m=80.0)
    x, y = _points(t, 5000, margin=1.0)  # keep clear of the half-cell clamped border
    th = np.radians(direction)
    truth = 80.0 + np.tan(np.radians(slope)) * ((x - 300) * np.cos(th) + (y - 200) * np.sin(th))
    assert np.max(np.abs(t.depth(x, y) - truth)) < 1e-9
    assert np.max(np.abs(t.depth(x, y, method="bicubic") - truth)) < 1e-9
    assert np.allclose(t.slope_deg()[1:-1, 1:-1], slope, atol=1e-9)


def test_plane_direction_is_downslope_ccw_from_east() -> None:
    """direction_deg = 90 means depth increases northwards (y), not eastwards."""
    t = _build("plane", slope_deg=2.0, direction_deg=90.0)
    assert t.depth(300.0, 350.0) > t.depth(300.0, 50.0)
    assert abs(float(t.depth(50.0, 200.0) - t.depth(550.0, 200.0))) < 1e-9


def test_sine_matches_analytic_within_interpolation_error() -> None:
    """A sine ripple matches A sin(2 pi s / L + phase) exactly at cell centres and within
    the bilinear error bound (r^2/8 * |f''| per axis) off-grid; bicubic is closer."""
    amp, wavelength, direction, phase = 4.0, 50.0, 20.0, 30.0
    t = _build(
        "sine", amplitude_m=amp, wavelength_m=wavelength, direction_deg=direction, phase_deg=phase
    )
    th = np.radians(direction)

    def truth(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        s = (x - 300) * np.cos(th) + (y - 200) * np.sin(th)
        return 100.0 + amp * np.sin(2 * np.pi * s / wavelength + np.radians(phase))

    xc, yc = t.grid.cell_centers()
    xx, yy = np.meshgrid(xc, yc)
    assert np.max(np.abs(t.grid.z - truth(xx, yy))) < 1e-9
    x, y = _points(t, 5000, margin=4.0)
    k = 2 * np.pi / wavelength
    bound = 2 * (2.0**2 / 8) * amp * k**2
    err_lin = np.abs(t.depth(x, y) - truth(x, y))
    err_cub = np.abs(t.depth(x, y, method="bicubic") - truth(x, y))
    assert err_lin.max() <= bound
    assert err_cub.max() < 0.25 * err_lin.max()


def test_fractal_relief_and_power_law_spectrum() -> None:
    """fBm: peak-to-peak equals relief_m; the radially averaged power spectrum falls as
    k^-(2 + 2H) well above the corner wavenumber (H = 1 - roughness)."""
    rough = 0.3
    t = build_terrain(
        {
            "kind": "fractal",
            "extent_m": [2048, 2048],
            "resolution_m": 4.0,
            "roughness": rough,
            "corner_wavelength_m": 400.0,
            "relief_m": 50.0,
        },
        np.random.default_rng(5),
    )
    z = t.grid.z
    assert np.ptp(z) == pytest.approx(50.0, rel=1e-9)
    assert z.mean() == pytest.approx(100.0, abs=1e-6)
    power = np.abs(np.fft.fft2(z - z.mean())) ** 2
    k = 2 * np.pi * np.fft.fftfreq(z.shape[0], d=4.0)
    kk = np.hypot(k[:, None], k[None, :])
    k0 = 2 * np.pi / 400.0
    edges = np.geomspace(6 * k0, 0.5 * np.pi / 4.0, 12)
    centres, means = [], []
    for lo, hi in itertools.pairwise(edges):
        sel = (kk >= lo) & (kk < hi)
        centres.append(np.sqrt(lo * hi))
        means.append(power[sel].mean())
    slope = np.polyfit(np.log(centres), np.log(means), 1)[0]
    assert slope == pytest.approx(-2 * (2 - rough), abs=0.3)


@pytest.mark.parametrize(
    "kind, min_share",
    [
        ("fractal", 0.9),
        ("ripples", 0.75),
        ("reef", 0.7),
        ("seamount", 0.75),
        ("canyon", 0.75),
    ],
)
def test_defaults_have_registrable_relief(kind: str, min_share: float) -> None:
    """Default seabeds sampled on the 5 m submap grid: the depth std in 5 x 5-cell windows
    exceeds 1 m on most of the area (texture for terrain-gradient features)."""
    t = build_terrain({"kind": kind, "resolution_m": 5.0}, np.random.default_rng(0))
    z = t.grid.z
    mean = uniform_filter(z, 5)
    std = np.sqrt(np.maximum(uniform_filter(z * z, 5) - mean**2, 0.0))
    assert np.mean(std > 1.0) >= min_share


def test_ripples_wavelength_and_direction() -> None:
    """The ripple spectrum peaks at the configured wavelength and wave direction."""
    t = build_terrain(
        {
            "kind": "ripples",
            "extent_m": [1024, 1024],
            "resolution_m": 2.0,
            "relief_m": 0.0,
            "wavelength_m": 40.0,
            "direction_deg": 30.0,
        },
        np.random.default_rng(2),
    )
    z = t.grid.z - t.grid.z.mean()
    power = np.abs(np.fft.fft2(z)) ** 2
    f = np.fft.fftfreq(z.shape[0], d=2.0)
    i, j = np.unravel_index(np.argmax(power), power.shape)
    fy, fx = f[i], f[j]
    assert 1 / np.hypot(fx, fy) == pytest.approx(40.0, rel=0.1)
    angle = np.degrees(np.arctan2(fy, fx)) % 180
    assert min(abs(angle - 30.0), 180 - abs(angle - 30.0)) < 5.0


def test_seamount_summit_height_and_position() -> None:
    """Without background the summit is at center_m, height_m above the plain."""
    t = build_terrain(
        {
            "kind": "seamount",
            "extent_m": [2000, 2000],
            "resolution_m": 10.0,
            "relief_m": 0.0,
            "mean_depth_m": 300.0,
            "height_m": 150.0,
            "radius_m": 400.0,
            "center_m": [700.0, 1200.0],
        },
        np.random.default_rng(0),
    )
    i, j = np.unravel_index(np.argmin(t.grid.z), t.grid.shape)
    xc, yc = t.grid.cell_centers()
    assert abs(xc[j] - 700) <= 5 and abs(yc[i] - 1200) <= 5
    assert t.grid.z.min() == pytest.approx(150.0, abs=0.1)
    assert float(t.depth(700.0 + 400.0, 1200.0)) == pytest.approx(300 - 150 * np.exp(-2), abs=0.2)


def test_canyon_cross_profile_and_down_axis_gradient() -> None:
    """Straight canyon: full incision on the axis, half at width/2, deepening down-axis."""
    t = build_terrain(
        {
            "kind": "canyon",
            "extent_m": [2000, 2000],
            "resolution_m": 5.0,
            "relief_m": 0.0,
            "meander_amplitude_m": 0.0,
            "direction_deg": 0.0,
            "width_m": 300.0,
            "depth_m": 60.0,
            "axis_gradient": 0.01,
        },
        np.random.default_rng(0),
    )
    centre = float(t.depth(1000.0, 1000.0))
    assert centre == pytest.approx(160.0, abs=0.5)
    assert float(t.depth(1000.0, 1150.0)) == pytest.approx(130.0, abs=1.0)
    assert float(t.depth(1000.0, 1900.0)) == pytest.approx(100.0, abs=0.1)
    assert float(t.depth(1800.0, 1000.0)) - float(t.depth(200.0, 1000.0)) == pytest.approx(
        16.0, abs=0.5
    )


def test_reef_patches_rise_and_are_rough() -> None:
    """Reef patches only lift the seabed, reaching about patch_height_m above the base,
    and carry fine roughness the smooth base lacks."""
    t = build_terrain(
        {
            "kind": "reef",
            "extent_m": [1500, 1500],
            "resolution_m": 2.0,
            "relief_m": 0.0,
            "patch_count": 15,
            "patch_height_m": 8.0,
            "patch_roughness_m": 0.0,
        },
        np.random.default_rng(3),
    )
    z = t.grid.z
    assert z.max() <= 100.0 + 1e-9
    assert 100.0 - z.min() == pytest.approx(8.0, abs=1.0)
    rough = build_terrain(
        {
            "kind": "reef",
            "extent_m": [1500, 1500],
            "resolution_m": 2.0,
            "relief_m": 0.0,
            "patch_count": 15,
            "patch_height_m": 8.0,
            "patch_roughness_m": 4.0,
        },
        np.random.default_rng(3),
    ).grid.z
    texture = rough - z
    inside = z < 100.0 - 2.0
    outside = z >= 100.0 - 1e-9
    assert np.std(texture[inside]) > 0.3 and np.all(texture[outside] == 0)


def test_mix_sums_component_anomalies() -> None:
    """A mix of a plane and a sine equals mean depth + both analytic anomalies."""
    plane = {"kind": "plane", "slope_deg": 1.0, "direction_deg": 0.0}
    sine = {"kind": "sine", "amplitude_m": 3.0, "wavelength_m": 100.0, "direction_deg": 90.0}
    mix = _build("mix", components=[plane, sine], mean_depth_m=90.0).grid.z
    p = _build("plane", slope_deg=1.0, direction_deg=0.0).grid.z - 100.0
    s = _build("sine", amplitude_m=3.0, wavelength_m=100.0, direction_deg=90.0).grid.z - 100.0
    assert np.allclose(mix, 90.0 + p + s, atol=1e-9)


def test_mix_rejects_component_lattice_fields() -> None:
    """Components may not set the shared lattice fields (the mix's apply)."""
    with pytest.raises(ConfigError, match="components"):
        parse_terrain_config(
            {"kind": "mix", "components": [{"kind": "fractal", "resolution_m": 1}]}
        )


def test_origin_shifts_the_frame() -> None:
    """``origin`` is the frame origin measured from the SW corner: the grid moves by -origin
    and the same seabed point keeps its depth."""
    a = _build("fractal")
    b = _build("fractal", origin=[100.0, 50.0])
    assert b.grid.x0 == -100.0 and b.grid.y0 == -50.0
    x, y = _points(a, 100, margin=5.0)
    assert np.allclose(a.depth(x, y), b.depth(x - 100.0, y - 50.0))


def test_outside_points_are_nan_and_not_contained() -> None:
    """Queries outside the extent return NaN and ``contains`` is False there."""
    t = _build("fractal")
    x = np.array([-1.0, 10.0, 601.0, 300.0])
    y = np.array([10.0, -0.5, 10.0, 200.0])
    d = t.depth(x, y)
    assert np.isnan(d[:3]).all() and np.isfinite(d[3])
    assert t.contains(x, y).tolist() == [False, False, False, True]


@pytest.mark.parametrize(
    "data, where",
    [
        ({"kind": "plane", "slope_deg": 10.0, "mean_depth_m": 20.0}, "terrain.mean_depth_m"),
        ({"kind": "fractal", "relief_m": -1.0}, "terrain.relief_m"),
        ({"kind": "fractal", "colour": "blue"}, "terrain.colour"),
        ({"kind": "seamount", "height_m": 300.0, "mean_depth_m": 200.0}, "terrain"),
        ({"kind": "volcano"}, "terrain.kind"),
        (
            {"kind": "mix", "components": [{"kind": "ripples", "wavelength_m": -1}]},
            "terrain.components.0.wavelength_m",
        ),
    ],
)
def test_bad_config_raises_config_error_naming_field(data: dict, where: str) -> None:
    """Bad terrain input gives ConfigError whose location names the field."""
    with pytest.raises(ConfigError) as err:
        build_terrain(
            {**SMALL, **data} if data["kind"] != "volcano" else data, np.random.default_rng(0)
        )
    assert err.value.where == where or (where == "terrain" and err.value.where.startswith(where))


def test_fast_bilinear_agrees_with_core_grid_sample() -> None:
    """Terrain.depth (flat-index bilinear) equals the core Grid.sample reference everywhere:
    interior, clamped border, outside, and around NaN holes."""
    t = _build("fractal")
    z = t.grid.z.copy()
    z[50:53, 70:75] = np.nan
    z[0, 0] = np.nan
    holed = Terrain(grid=t.grid.with_z(z), name="fractal")
    rng = np.random.default_rng(9)
    x = np.concatenate([rng.uniform(-5, 605, 20000), np.linspace(138, 152, 200), [0.0, 600.0]])
    y = np.concatenate([rng.uniform(-5, 405, 20000), np.linspace(98, 108, 200), [0.0, 400.0]])
    got, ref = holed.depth(x, y), holed.grid.sample(x, y)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    assert np.nanmax(np.abs(got - ref)) < 1e-9
    assert np.isnan(holed.depth(141.0, 103.0)) and not holed.contains(141.0, 103.0)
    bicubic = holed.depth(x, y, method="bicubic")
    assert np.array_equal(np.isnan(bicubic), np.isnan(ref))  # holes respected by bicubic too


def test_fbm_is_not_periodic_across_the_edges() -> None:
    """The FFT is padded: the north row does not continue into the south row (a periodic
    field would make them neighbours)."""
    z = _build("fractal").grid.z
    adjacent = np.mean(np.abs(z[1] - z[0]))
    assert np.mean(np.abs(z[-1] - z[0])) > 5 * adjacent
    assert np.mean(np.abs(z[:, -1] - z[:, 0])) > 5 * np.mean(np.abs(z[:, 1] - z[:, 0]))


@settings(derandomize=True, deadline=None, max_examples=40)
@given(
    slope=st.floats(0.0, 30.0),
    direction=st.floats(-180.0, 180.0),
    resolution=st.sampled_from([0.5, 1.0, 2.0, 3.0, 7.5]),
    origin=st.tuples(st.floats(-500, 500), st.floats(-500, 500)),
)
def test_any_plane_is_sampled_exactly(
    slope: float, direction: float, resolution: float, origin: tuple[float, float]
) -> None:
    """For any slope, direction, resolution and frame origin, bilinear and bicubic depth
    reproduce the analytic plane at arbitrary points inside the grid."""
    t = build_terrain(
        {
            "kind": "plane",
            "extent_m": [150.0, 90.0],
            "resolution_m": resolution,
            "slope_deg": slope,
            "direction_deg": direction,
            "mean_depth_m": 200.0,
            "origin": list(origin),
        },
        np.random.default_rng(0),
    )
    w, h = t.grid.width_m, t.grid.height_m
    x, y = _points(t, 200, margin=resolution / 2)
    th = np.radians(direction)
    sx, sy = x - t.grid.x0 - w / 2, y - t.grid.y0 - h / 2
    truth = 200.0 + np.tan(np.radians(slope)) * (sx * np.cos(th) + sy * np.sin(th))
    assert np.max(np.abs(t.depth(x, y) - truth)) < 1e-8
    assert np.max(np.abs(t.depth(x, y, method="bicubic") - truth)) < 1e-8


def test_terrain_pickles_for_process_pools() -> None:
    """A Terrain (with its query caches filled) survives pickling unchanged (sweeps run
    scenarios in other processes)."""
    t = _build("reef")
    t.depth([10.0], [10.0], method="bicubic")
    again = pickle.loads(pickle.dumps(t))
    assert np.array_equal(again.grid.z, t.grid.z) and again.geo == t.geo
    x, y = _points(t, 100, margin=1.0)
    assert np.array_equal(again.depth(x, y, method="bicubic"), t.depth(x, y, method="bicubic"))
