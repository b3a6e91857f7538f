"""The server's own map: the decoded grids it holds at its optimised anchors. A codec that
destroys the grids leaves the re-navigated ``map.tif`` untouched but ruins the server map."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from cslam_sim.codecs.base import CODECS
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import load_scenario
from tests.conftest import SMALL


def _scenario():
    data = copy.deepcopy(SMALL)
    data.update(duration_s=900, codec={"kind": "png"}, comms={"channel": {"kind": "ideal"}},
                server={"frontend": {"kind": "none"}})
    return load_scenario(data)


@pytest.fixture(scope="module")
def honest():
    return run_scenario(_scenario())


def test_server_map_holds_every_submap_and_scores_near_the_renavigation(honest):
    sm = honest.metrics["server_map"]
    assert sm["submaps"] == honest.metrics["submaps"]
    assert sm["map_coverage"] > 0.9
    # PNG at 0.1 m steps restores the grids closely: its map error is near the re-navigated map's
    assert sm["map_error_m"] < 2.0 * honest.metrics["map_error_m"] + 0.5
    assert honest.products["bathy"]["dems"]["server"].shape == honest.products["bathy"]["dems"]["est"].shape


def test_a_destroying_codec_ruins_the_server_map_only(honest, monkeypatch):
    factory = CODECS.get("png")

    class Flattening:
        def __init__(self, params) -> None:  # noqa: ANN001
            self.inner = factory(params)
            self.codec_id, self.label = self.inner.codec_id, self.inner.label

        def encode(self, grid, ctx):  # noqa: ANN001
            return self.inner.encode(grid, ctx)

        def decode(self, data, ctx):  # noqa: ANN001
            g = self.inner.decode(data, ctx)
            return g.with_z(np.where(g.valid, np.nanmean(g.z) + 40.0, np.nan).astype(g.z.dtype))

    monkeypatch.setitem(CODECS._items, "png", Flattening)
    ruined = run_scenario(_scenario())
    # the re-navigation uses the vehicles' own soundings: without loop closures nothing changes
    assert np.array_equal(ruined.products["bathy"]["dems"]["est"].z, honest.products["bathy"]["dems"]["est"].z, equal_nan=True)
    assert ruined.metrics["map_error_m"] == honest.metrics["map_error_m"]
    # the server map is built from what the server decoded (its own submaps stay exact)
    assert ruined.metrics["server_map"]["map_error_m"] > 5.0 * honest.metrics["server_map"]["map_error_m"]
