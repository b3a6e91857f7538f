"""The fleet scenario: ten AUV clients and a hub over a seabed of at least 20 km^2 whose
diagonal stays within the channel's range, a day long, with a TDMA cycle that fits
between a client's submaps; its first two hours (``--set duration_s=7200``) for CI."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from cslam_sim.comms.mac import tdma_schedule
from cslam_sim.comms.modem import frame_airtime_s
from cslam_sim.scenario import load_scenario

FLEET = Path(__file__).resolve().parents[2] / "scenarios" / "fleet.yaml"
TWO_HOURS = ["duration_s=7200"]


@pytest.fixture(scope="module")
def fleet():
    return load_scenario(FLEET)


def test_fleet_is_ten_clients_for_a_day_over_twenty_square_km(fleet):
    assert fleet.duration_s == 24 * 3600
    clients = [v for v in fleet.vehicles if v.name != fleet.server_vehicle]
    assert len(clients) == 10 and all(v.sensors for v in clients)
    assert {v.plan.kind for v in clients} == {"lawnmower"}
    assert {v.plan.heading_deg % 180 for v in clients} == {0.0, 90.0}  # crossing lines
    w, h = fleet.terrain.extent_m
    assert w * h >= 20e6
    assert math.hypot(w, h) <= fleet.comms.channel.comm_range_m
    assert fleet.codec.kind == "ido" and fleet.comms.channel.kind == "protocol"
    assert fleet.comms.modem.data_rate_bps == 200


def test_fleet_cycle_fits_ten_percent_below_the_submap_period(fleet):
    """One slot per client (the hub only receives), guards from the plans' farthest
    client-to-hub distance, the cycle <= 0.9 x 200 s; the tdma defaults would not fit."""
    names = [v.name for v in fleet.vehicles]
    schedule = tdma_schedule(fleet.comms.mac, names, fleet.comms.modem, 1500.0)
    assert [n for n, *_ in schedule] == [n for n in names if n != fleet.server_vehicle]
    frame_s = frame_airtime_s(fleet.comms.modem.max_frame_bytes - 8, fleet.comms.modem)
    assert all(f == pytest.approx(frame_s) for _, _, f, _ in schedule)
    # the hub circles the centre: no client is farther than the half diagonal of the plans
    assert 3000.0 < fleet.comms.mac.max_range_m < 3500.0
    cycle = sum(f + g for *_, f, g in schedule)
    assert cycle <= 0.9 * fleet.submaps.pings / 1.0
    default = load_scenario(FLEET, ["comms.mac.kind=tdma", "comms.modem.max_frame_bytes=512"])
    full = tdma_schedule(default.comms.mac, names, default.comms.modem, 1500.0)
    assert sum(f + g for *_, f, g in full) > 1.5 * fleet.submaps.pings


def test_fleet_submap_messages_fit_one_frame(fleet):
    """The IDO byte budget plus the navigation, link and modem headers is one frame, so no
    submap takes a second frame (and a second TDMA cycle)."""
    from cslam_sim.comms.link import LINK_HEADER_BYTES
    from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES

    modem = fleet.comms.modem
    assert fleet.codec.max_bytes is not None
    assert fleet.codec.max_bytes + NAV_HEADER_BYTES + LINK_HEADER_BYTES + modem.header_bytes \
        == modem.max_frame_bytes


def test_fleet_two_hour_version_validates():
    sc = load_scenario(FLEET, TWO_HOURS)
    assert sc.duration_s == 7200 and sc.comms.mac == load_scenario(FLEET).comms.mac


@pytest.mark.slow
def test_fleet_two_hour_mission_builds_over_its_terrain():
    """What `cslam-sim validate` also checks: the mission built over its terrain (about a
    minute: the terrain, eleven tracks and their sensing)."""
    from cslam_sim.experiments.run.preflight import check_before_mission

    mission = check_before_mission(load_scenario(FLEET, TWO_HOURS))
    assert mission.end_time_s == 7200.0


@pytest.mark.slow
def test_fleet_half_hour_on_a_lossless_channel_delivers_every_submap():
    """Ten clients through the fleet's TDMA cycle, every frame decodable: no collision, no
    half-duplex loss, and every submap queued early enough to get a slot arrives (the
    others are still queued or on air at the end)."""
    from cslam_sim.experiments.run.mission import run_scenario

    sc = load_scenario(FLEET, ["duration_s=1800", "outputs.figures=false", "outputs.replay=false",
                               "comms.channel.p_detection=1", "comms.channel.p_decoding=1"])
    packets = run_scenario(sc).metrics["packets"]
    causes = packets["frame_causes"]
    assert causes["collision"] == causes["half_duplex"] == causes["loss"] == causes["queue_drop"] == 0
    assert packets["offered"] >= 80  # 10 clients x 9 submaps closed within 1800 s
    # at most one cycle (173 s) of messages per client may still wait for their slot
    assert packets["delivered"] >= packets["offered"] - 10
