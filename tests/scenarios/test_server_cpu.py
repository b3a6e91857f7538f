"""The server's CPU account (``timing.server_cpu_s``): each received submap's processing is
timed once, the outermost call only (a message's decode and its fusion are one block), and
it is real process time spent inside the server."""

from __future__ import annotations

import time
import types

from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline
from cslam_sim.slam import server as server_module

SHORT = ["duration_s=900", "comms.channel.kind=ideal"]


def test_each_receive_is_timed_once(monkeypatch):
    """With a clock that advances one second per reading, the account equals the number
    of products the server received (messages and its own products, duplicates included)."""
    ticks = iter(range(10**6))
    calls = {"n": 0}
    fake = types.SimpleNamespace(perf_counter=time.perf_counter, process_time=lambda: float(next(ticks)))
    monkeypatch.setattr(server_module, "time", fake)
    mission = Mission(load_scenario("scenarios/default.yaml", SHORT, seed=1))
    pipeline = attach_pipeline(mission)
    srv = pipeline.server
    for name in ("receive_message", "receive_own"):
        orig = getattr(srv, name)

        def counted(*a, _orig=orig, **k):
            calls["n"] += 0 if srv._receiving else 1  # outermost calls only
            return _orig(*a, **k)

        monkeypatch.setattr(srv, name, counted)
    mission.run()
    assert len(srv.entries) >= 3
    assert srv.cpu_s == calls["n"] >= len(srv.entries)


def test_server_cpu_is_part_of_the_process_time():
    mission = Mission(load_scenario("scenarios/default.yaml", SHORT, seed=1))
    pipeline = attach_pipeline(mission)
    c0 = time.process_time()
    mission.run()
    total = time.process_time() - c0
    assert 0.0 < pipeline.server.cpu_s < total
