"""BAG input (``terrain.kind: grid`` with a ``.bag`` file): the shipped BAG 2.0 sample is read
with the right sign, orientation, placement, CRS and uncertainty layer; the shipped
variable-resolution sample is refused with exit 2."""

import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

h5py = pytest.importorskip("h5py")

from cslam_sim.errors import ConfigError
from cslam_sim.io.bag import BAG_NODATA, _wkt_label, read_bag
from cslam_sim.world.terrain.base import build_terrain, parse_terrain_config
from cslam_sim.io.readers import read_any

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "bag"
SAMPLE = DATA / "sample-2.0.1.bag"
VR_SAMPLE = DATA / "Sample_VR_BAG-gzip.bag"
SW_CENTRE = (687910.0, 5554620.0)  # the sample's south-west corner point (a cell centre)


def _raw(path: Path) -> tuple[np.ndarray, np.ndarray]:
    with h5py.File(path, "r") as h5:
        return h5["BAG_root/elevation"][()].astype(float), h5["BAG_root/uncertainty"][()].astype(float)


def _terrain(path: Path, **extra):
    cfg = parse_terrain_config({"kind": "grid", "path": str(path), "land": "keep", **extra})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the sample's inconsistent NE corner
        return build_terrain(cfg, np.random.default_rng(0))


def test_sample_is_read_as_depth_with_rows_north_and_centre_corners():
    elev, unc = _raw(SAMPLE)
    with pytest.warns(UserWarning, match="north-east corner"):
        src = read_bag(str(SAMPLE))
    assert src.values_hint == "elevation" and src.crs == "EPSG:26919"  # UTM 19N, NAD83 (WKT)
    assert src.z.shape == (100, 100)
    # corner points are cell centres; 10 m cells from the XML resolution
    assert (src.xs[0], src.ys[0]) == SW_CENTRE
    assert np.allclose(np.diff(src.xs), 10.0) and np.allclose(np.diff(src.ys), 10.0)
    # rows run south to north in the file and in the grid (no flip): row 0 = southern row
    np.testing.assert_array_equal(src.z, elev)
    np.testing.assert_array_equal(src.layers["uncertainty_m"], unc)
    assert src.extra["bag_version"] == "2.0.1" and "Transverse_Mercator" in src.extra["crs_wkt"]


def test_terrain_from_sample_depth_is_minus_elevation_and_keeps_uncertainty():
    elev, unc = _raw(SAMPLE)
    t = _terrain(SAMPLE)
    g = t.grid
    assert g.shape == (100, 100) and g.resolution_m == 10.0
    np.testing.assert_allclose(g.z, -elev, atol=1e-9)  # positive up -> depth positive down
    assert g.z[-1, 1] == pytest.approx(-elev[-1, 1]) and elev[-1, 1] > elev[0, 1]  # north row last
    # the grid edge is half a cell outside the corner (centre) points
    assert t.geo["origin_native"] == pytest.approx((SW_CENTRE[0] - 5.0, SW_CENTRE[1] - 5.0))
    assert t.geo["crs"] == "EPSG:26919" and t.geo["format"] == "BAG"
    assert t.geo["bag_corner_mismatch_m"] > 1000.0
    layer = t.layers["uncertainty_m"]
    assert layer.shape == g.shape and (layer.x0, layer.y0) == (g.x0, g.y0)
    np.testing.assert_allclose(layer.z, unc, atol=1e-9)


def test_sample_resampled_to_the_scenario_resolution_layer_follows():
    t = _terrain(SAMPLE, resolution_m=20.0)
    assert t.grid.shape == (50, 50) and t.layers["uncertainty_m"].shape == (50, 50)
    elev, _ = _raw(SAMPLE)
    # a 20 m cell centre lies between four 10 m centres: the bilinear mean of them
    assert t.grid.z[0, 0] == pytest.approx(-elev[0:2, 0:2].mean(), abs=1e-6)


def test_nodata_cells_become_holes_in_depth_and_uncertainty(tmp_path):
    path = tmp_path / "holes.bag"
    shutil.copyfile(SAMPLE, path)
    with h5py.File(path, "r+") as h5:
        h5["BAG_root/elevation"][40, 60] = BAG_NODATA
        h5["BAG_root/uncertainty"][40, 60] = BAG_NODATA
    t = _terrain(path)
    assert np.isnan(t.grid.z[40, 60]) and np.isnan(t.layers["uncertainty_m"].z[40, 60])
    assert np.isfinite(t.grid.z).sum() == 100 * 100 - 1
    assert np.nanmax(np.abs(t.grid.z)) < 100.0  # no 1e6 leaked into the depth


def test_positive_up_sample_is_all_land_by_default():
    """Elevations 0-99.99 m are above the sea surface: with the default land handling there
    is no seabed left, which only holds if the sign was converted."""
    cfg = parse_terrain_config({"kind": "grid", "path": str(SAMPLE)})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with pytest.raises(ConfigError, match="no valid depth"):
            build_terrain(cfg, np.random.default_rng(0))


def test_variable_resolution_bag_is_refused_with_a_clear_message():
    with pytest.raises(ConfigError) as err:
        read_any(str(VR_SAMPLE))
    assert "variable-resolution" in str(err.value) and str(VR_SAMPLE) in str(err.value)


def test_variable_resolution_bag_exits_2_naming_the_file(tmp_path):
    scenario = {"name": "vr", "terrain": {"kind": "grid", "path": str(VR_SAMPLE)}}
    f = tmp_path / "vr.yaml"
    f.write_text(yaml.safe_dump(scenario))
    res = subprocess.run([sys.executable, "-m", "cslam_sim", "validate", str(f)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120, check=False)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "variable-resolution BAG" in lines[0] and "Sample_VR_BAG" in lines[0]


@pytest.mark.parametrize(("wkt", "label"), [
    (('PROJCS["x",GEOGCS["g",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257]]],'
      'PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],'
      'PARAMETER["central_meridian",15],PARAMETER["scale_factor",0.9996],'
      'PARAMETER["false_easting",500000],PARAMETER["false_northing",10000000],UNIT["metre",1]]'),
     "EPSG:32733"),
    (('PROJCS["x",GEOGCS["g",DATUM["d",SPHEROID["s",1,1]]],UNIT["metre",1],'
      'AUTHORITY["EPSG","3006"]]'), "EPSG:3006"),
    (('GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257]],'
      'UNIT["degree",0.0174532925199433]]'), "EPSG:4326"),
    (('PROJCS["custom",GEOGCS["g",DATUM["d",SPHEROID["s",1,1]]],'
      'PROJECTION["Lambert_Conformal_Conic_2SP"],UNIT["metre",1]]'), "local"),
])
def test_wkt_crs_labels(wkt, label):
    assert _wkt_label("f.bag", wkt) == label


def test_non_metre_projected_crs_is_refused():
    wkt = 'PROJCS["ft",GEOGCS["g",DATUM["d",SPHEROID["s",1,1]]],UNIT["US survey foot",0.3048006096]]'
    with pytest.raises(ConfigError, match="not metres"):
        _wkt_label("f.bag", wkt)
