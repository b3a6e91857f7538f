"""Server vehicle: navigation headers, odometry chaining across lost submaps."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES, pack_nav, unpack_nav
from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.slam.server import Server
from tests.conftest import SMALL


def test_nav_header_round_trip_and_truncation():
    cov = np.array([[4.0, 0.5, 0.01], [0.5, 9.0, 0.02], [0.01, 0.02, 1e-4]])
    msg = pack_nav(0, 2, 17, 1234.5, np.array([100.25, -50.5, 0.3]), cov) + b"payload"
    nav, rest = unpack_nav(msg)
    assert (nav.product_type, nav.vehicle_index, nav.index) == (0, 2, 17) and rest == b"payload"
    assert msg[0] == 0x01  # a submap's first byte is the header version alone, as before product types
    assert np.allclose(nav.anchor_cov, cov, rtol=1e-6) and np.allclose(nav.anchor_dr, [100.25, -50.5, 0.3])
    with pytest.raises(DecodeError):
        unpack_nav(msg[: NAV_HEADER_BYTES - 1])


@pytest.fixture(scope="module")
def mission_submaps():
    data = {**SMALL, "duration_s": 1000, "server": {"frontend": {"kind": "none"}}, "codec": {"kind": "png"}}
    sc = load_scenario(data)
    m = Mission(sc)
    m.run()
    return sc, m


def make_server(sc, m):
    names = m.vehicle_names
    return Server(sc.server, build_codec(sc.codec), names, {n: m.tracks[n].dr[0] for n in names},
                  {n: 0.0 for n in names}, {v.name: v.dr.noise_level for v in sc.vehicles}, m.streams,
                  owner=sc.server_vehicle)


def messages(sc, m, vehicle):
    codec, ctx = build_codec(sc.codec), CodecContext()
    vid = m.vehicle_names.index(vehicle)
    out = []
    for sm in m.submaps:
        if sm.vehicle == vehicle:
            out.append((sm, pack_nav(0, vid, sm.index, float(sm.ping_times_s[sm.anchor_ping]), sm.anchor_dr,
                                     sm.anchor_cov) + codec.encode(sm.grid, ctx)))
    return out


def test_lost_submap_keeps_the_chain_connected(mission_submaps):
    """Dropping submap 1 links 0 -> 2 by odometry; without loop closures the optimum
    reproduces the DR anchors (odometry composes exactly)."""
    sc, m = mission_submaps
    server = make_server(sc, m)
    msgs = messages(sc, m, "a")
    assert len(msgs) >= 4
    for k, (sm, msg) in enumerate(msgs):
        if k != 1:
            server.receive_message(msg, float(sm.t_end_s))
    edges = [(e.i, e.j) for e in server.graph.odometry() if e.vehicle == "a"]
    # nodes are submap index + 1 (node 0 = the known start pose)
    assert (0, 1) in edges and (1, 3) in edges and (1, 2) not in edges
    res = server.graph.optimize()
    est = server.anchor_estimates()
    for sm, _ in msgs:
        if sm.index != 1:
            assert np.allclose(est[sm.key][:2], sm.anchor_dr[:2], atol=1e-3)
    assert res.poses  # the optimiser ran on a connected graph


def test_corrupted_message_is_counted_not_decoded(mission_submaps):
    sc, m = mission_submaps
    server = make_server(sc, m)
    sm, msg = messages(sc, m, "b")[0]
    server.receive_message(msg[: NAV_HEADER_BYTES + 10], 10.0)
    assert server.decode_failures == 1 and not server.entries
    server.receive_message(msg, 11.0)
    assert list(server.entries) == [("b", 0)]


def test_a_message_of_an_unknown_product_type_is_counted_lost_with_a_warning(mission_submaps):
    """The header's product type (high nibble of byte 0) names a kind no one registered:
    the message is dropped and counted, never decoded as a submap."""
    sc, m = mission_submaps
    server = make_server(sc, m)
    sm, msg = messages(sc, m, "b")[0]
    foreign = bytes([(9 << 4) | (msg[0] & 0x0F)]) + msg[1:]
    with pytest.warns(UserWarning, match="unknown product type 9"):
        server.receive_message(foreign, 10.0)
    assert server.decode_failures == 1 and server.unknown_products == {9: 1}
    assert not server.entries and not server.anchors and len(server.store) == 0
    server.receive_message(msg, 11.0)  # the same bytes with product type 0: a submap
    assert list(server.entries) == [("b", 0)] and server.decode_failures == 1


@pytest.mark.parametrize("frontend", ["ttt", "ga", "icp", "none"])
def test_every_frontend_runs_through_the_server(mission_submaps, frontend):
    """Every registered front-end kind registers real submaps through the server (the ICP
    one used to fail at its first registration)."""
    from cslam_sim.slam.config import FRONTENDS, ServerConfig

    assert frontend in FRONTENDS
    sc, m = mission_submaps
    cfg = ServerConfig.model_validate({**sc.server.model_dump(), "frontend": {"kind": frontend}})
    names = m.vehicle_names
    server = Server(cfg, build_codec(sc.codec), names, {n: m.tracks[n].dr[0] for n in names},
                    {n: 0.0 for n in names}, {v.name: v.dr.noise_level for v in sc.vehicles}, m.streams,
                    owner=sc.server_vehicle)
    sent = sorted(((float(sm.t_end_s), msg) for v in names for sm, msg in messages(sc, m, v)),
                  key=lambda t: t[0])
    for t, msg in sent:
        server.receive_message(msg, t)
    assert len(server.entries) == len(sent) and server.decode_failures == 0
    if frontend != "none":
        assert server.records, f"{frontend}: no candidate was ever registered"
    server.finish()
    assert len(server.store) == len(sent)


def test_anchors_received_after_the_last_optimisation_keep_its_correction(mission_submaps):
    """A product the server received after its last optimisation is joined to the graph
    by odometry alone: its final estimate (the trajectory, the map's anchors, the store)
    is its DR moved by the correction of the latest optimised anchor, not its raw DR."""
    from cslam_sim.core import se2

    sc, m = mission_submaps
    server = make_server(sc, m)
    msgs = messages(sc, m, "a")
    assert len(msgs) >= 4
    for sm, msg in msgs[:2]:
        server.receive_message(msg, float(sm.t_end_s))
    # a known-inlier constraint saying submap 1's anchor is 5 m east of its DR, then optimise
    first, second = msgs[0][0], msgs[1][0]
    moved = se2.compose(np.array([5.0, 0.0, 0.0]), second.anchor_dr)
    server.add_between(server.node("a", 0), server.node("a", second.index + 1), se2.between(m.tracks["a"].dr[0], moved),
                       np.diag([1e-4, 1e-4, 1e-8]))
    server.optimize()
    for sm, msg in msgs[2:4]:
        server.receive_message(msg, float(sm.t_end_s))  # no closure: no optimisation
    est = server.anchor_estimates()
    corr = se2.compose(est[second.key], se2.inverse(second.anchor_dr))
    assert np.hypot(*(est[second.key][:2] - second.anchor_dr[:2])) > 2.0  # the optimisation moved it
    for sm, _ in msgs[2:4]:
        assert np.allclose(est[sm.key], se2.compose(corr, sm.anchor_dr), atol=1e-9)
        assert np.hypot(*(est[sm.key][:2] - sm.anchor_dr[:2])) > 2.0
        raw = server.graph.poses()[("a", sm.index + 1)]
        assert np.allclose(raw, sm.anchor_dr)  # the graph itself still holds the initial DR value
    assert np.allclose(est[first.key], server.graph.poses()[("a", first.index + 1)])
    tr = m.tracks["a"]
    traj = server.trajectory("a", tr.t_s, tr.dr, tr.dr[0], float(tr.t_s[0]))
    last = msgs[3][0]
    k = int(np.searchsorted(tr.t_s, float(last.ping_times_s[last.anchor_ping])))
    assert np.allclose(traj[k:, :2], se2.compose(np.broadcast_to(corr, tr.dr[k:].shape), tr.dr[k:])[:, :2], atol=1e-6)


def test_after_every_solve_the_server_holds_each_anchor_as_the_graph_does():
    """The server rewrites only the estimates a solve moved: after every solve, full or
    cheap, each anchor's optimised pose is still bit for bit the graph's, and the sorted
    indices the server predicts unoptimised anchors from are those of every estimate."""
    from cslam_sim.slam.config import ServerConfig

    sc = load_scenario({**SMALL, "server": {"frontend": {"kind": "none"}}, "codec": {"kind": "png"}})
    m = Mission(sc)
    m.run()  # the whole 25 minutes: a few solves with closures
    cfg = ServerConfig.model_validate({**sc.server.model_dump(), "frontend": {"kind": "ttt"},
                                       "backend": {"schedule": "bounded", "bounded": {"step": "local", "growth": 100.0}}})
    names = m.vehicle_names
    server = Server(cfg, build_codec(sc.codec), names, {n: m.tracks[n].dr[0] for n in names},
                    {n: 0.0 for n in names}, {v.name: v.dr.noise_level for v in sc.vehicles}, m.streams,
                    owner=sc.server_vehicle)
    solve, methods = server.optimize, []

    def checked(final: bool = False) -> None:
        solve(final)
        res = server.graph.last_result
        methods.append(res.method)
        for key, anchor in server.anchors.items():
            label = (key[0], anchor.node)
            if label in res.poses:
                assert server._optimised(key).tobytes() == res.poses[label].tobytes(), (key, res.method)
        indices: dict = {}
        for veh, idx in sorted(server._estimate):
            indices.setdefault(veh, []).append(idx)
        assert server._estimated_indices == indices

    server.optimize = checked
    sent = sorted(((float(sm.t_end_s), msg) for v in names for sm, msg in messages(sc, m, v)),
                  key=lambda t: t[0])
    for t, msg in sent:
        server.receive_message(msg, t)
    server.optimize(final=True)
    assert any(meth.endswith("-frozen") for meth in methods) and not methods[-1].endswith("-frozen"), methods
