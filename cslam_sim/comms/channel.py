"""Probabilistic channel models: ``ideal``, ``protocol``, ``link_matrix``, ``gilbert_elliott``.

``protocol`` follows UnetStack's ProtocolChannelModel (Chitre et al. 2014, the network of
the ID(O) paper's case study VIII-C): with R the transmitter-receiver distance,
- R <= Rc: detected with p_detection, then decoded with p_decoding (success p_d * p_c);
- Rc < R <= Rd: may be detected (carrier sense, energy) but never decoded;
- R <= Ri: the frame interferes: frames overlapping at a receiver both collide;
- beyond Ri the frame is not heard at all.
``link_matrix`` replaces (p_d, p_c) by per ordered pair values; ``gilbert_elliott`` adds
bursty losses from a continuous-time good/bad Markov chain per ordered link on top of a
``protocol`` or ``link_matrix`` channel. ``ideal`` is handled by the network directly
(no medium at all: zero delay, no loss).

All draws come from named streams (``comms/channel``, ``comms/channel/ge/<src>-><dst>``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cslam_sim.comms.acoustics import mackenzie_sound_speed_mps
from cslam_sim.comms.base import CHANNELS, SOUND_SPEEDS, Link, RngFactory
from cslam_sim.comms.config import (
    FixedSoundSpeed,
    GilbertElliottChannelConfig,
    IdealChannelConfig,
    LinkMatrixChannelConfig,
    MackenzieSoundSpeed,
    ProtocolChannelConfig,
)
from cslam_sim.errors import ConfigError

_NOT_HEARD = Link("out_of_range", False, False, 0.0)
_FAR_INTERFERER = Link("out_of_range", False, True, 0.0)
_DETECTED_ONLY = Link("out_of_range", True, True, 0.0)
_OK = Link("ok", True, True, 0.0)
_LOST_DETECTED = Link("loss", True, True, 0.0)
_LOST_UNDETECTED = Link("loss", False, True, 0.0)


@SOUND_SPEEDS.register("fixed", config=FixedSoundSpeed)
def fixed_sound_speed_mps(cfg: FixedSoundSpeed) -> float:
    return cfg.speed_mps


@SOUND_SPEEDS.register("mackenzie", config=MackenzieSoundSpeed)
def mackenzie_config_sound_speed_mps(cfg: MackenzieSoundSpeed) -> float:
    return mackenzie_sound_speed_mps(cfg.temperature_c, cfg.salinity_ppt, cfg.depth_m)


def sound_speed_mps(cfg: Any) -> float:
    """The configured sound speed (m/s) of a ``SOUND_SPEEDS`` kind's parameters."""
    return SOUND_SPEEDS.get(cfg.kind)(cfg)


class UniformBuffer:
    """Uniform draws from a generator, fetched in blocks (same sequence as one by one)."""

    def __init__(self, rng: np.random.Generator, block: int = 4096) -> None:
        self._rng = rng
        self._block = block
        self._buf: list[float] = []
        self._pos = 0

    def next(self) -> float:
        if self._pos >= len(self._buf):
            self._buf = self._rng.random(self._block).tolist()
            self._pos = 0
        u = self._buf[self._pos]
        self._pos += 1
        return u


@CHANNELS.register("ideal", config=IdealChannelConfig)
class IdealChannel:
    """Marker model: the network bypasses the medium for ``ideal``."""

    kind = "ideal"
    uses_sinr = False

    def __init__(self, cfg: IdealChannelConfig, nodes: list[str], rng: RngFactory) -> None:
        self.sound_speed_mps = math.inf

    def link(self, src: str, dst: str, range_m: float, t_s: float) -> Link:
        return Link("ok", True, False, 0.0)

    def resolve(self, arrival: object, wire: bytes) -> tuple[str, bytes]:
        raise NotImplementedError("ideal channel has no SINR resolution")


class _RangeChannel:
    """Shared range logic of protocol-like channels."""

    uses_sinr = False

    def __init__(self, cfg: ProtocolChannelConfig | LinkMatrixChannelConfig, rng: RngFactory) -> None:
        self.sound_speed_mps = sound_speed_mps(cfg.sound_speed)
        self._rc = cfg.comm_range_m
        self._rd = cfg.detection_range_m
        self._ri = cfg.interference_range_m
        self._next_u = UniformBuffer(rng("comms/channel")).next

    def _probs(self, src: str, dst: str) -> tuple[float, float]:
        raise NotImplementedError

    def link(self, src: str, dst: str, range_m: float, t_s: float) -> Link:
        if range_m > self._ri:
            return _NOT_HEARD
        if range_m > self._rd:
            return _FAR_INTERFERER
        p_det, p_dec = self._probs(src, dst)
        u = self._next_u()
        if range_m > self._rc:
            return _DETECTED_ONLY if u < p_det else _FAR_INTERFERER
        if u < p_det * p_dec:
            return _OK
        return _LOST_DETECTED if u < p_det else _LOST_UNDETECTED

    def resolve(self, arrival: object, wire: bytes) -> tuple[str, bytes]:
        raise NotImplementedError("collision-flag channel")


@CHANNELS.register("protocol", config=ProtocolChannelConfig)
class ProtocolChannel(_RangeChannel):
    kind = "protocol"

    def __init__(self, cfg: ProtocolChannelConfig, nodes: list[str], rng: RngFactory) -> None:
        super().__init__(cfg, rng)
        self._p = (cfg.p_detection, cfg.p_decoding)

    def _probs(self, src: str, dst: str) -> tuple[float, float]:
        return self._p


@CHANNELS.register("link_matrix", config=LinkMatrixChannelConfig)
class LinkMatrixChannel(_RangeChannel):
    kind = "link_matrix"

    def __init__(self, cfg: LinkMatrixChannelConfig, nodes: list[str], rng: RngFactory) -> None:
        super().__init__(cfg, rng)
        self._default = (cfg.default_p_detection, cfg.default_p_decoding)
        self._pairs: dict[tuple[str, str], tuple[float, float]] = {}
        known = set(nodes)
        for i, lk in enumerate(cfg.links):
            for end, name in (("src", lk.src), ("dst", lk.dst)):
                if name not in known:
                    raise ConfigError(f"comms.channel.links.{i}.{end}", f"unknown node {name!r}")
            self._pairs[(lk.src, lk.dst)] = (lk.p_detection, lk.p_decoding)
        if cfg.symmetric:
            for (a, b), p in list(self._pairs.items()):
                self._pairs.setdefault((b, a), p)

    def _probs(self, src: str, dst: str) -> tuple[float, float]:
        return self._pairs.get((src, dst), self._default)


class _GeState:
    """Lazily advanced two-state Markov chain of one ordered link."""

    __slots__ = ("bad", "rng", "t_next")

    def __init__(self, rng: np.random.Generator, mean_good_s: float, mean_bad_s: float) -> None:
        self.rng = rng
        self.bad = bool(rng.random() < mean_bad_s / (mean_good_s + mean_bad_s))
        self.t_next = float(rng.exponential(mean_bad_s if self.bad else mean_good_s))


@CHANNELS.register("gilbert_elliott", "gilbert-elliott", "ge", config=GilbertElliottChannelConfig)
class GilbertElliottChannel:
    kind = "gilbert_elliott"
    uses_sinr = False

    def __init__(self, cfg: GilbertElliottChannelConfig, nodes: list[str], rng: RngFactory) -> None:
        base_cls = ProtocolChannel if cfg.base.kind == "protocol" else LinkMatrixChannel
        self._base = base_cls(cfg.base, nodes, rng)  # type: ignore[arg-type]
        self.sound_speed_mps = self._base.sound_speed_mps
        self._cfg = cfg
        self._rng = rng
        self._u = UniformBuffer(rng("comms/channel/ge_loss"))
        self._states: dict[tuple[str, str], _GeState] = {}

    def is_bad(self, src: str, dst: str, t_s: float) -> bool:
        """State of the link src->dst at time t_s (advancing its chain)."""
        st = self._states.get((src, dst))
        if st is None:
            st = _GeState(self._rng(f"comms/channel/ge/{src}->{dst}"), self._cfg.mean_good_s, self._cfg.mean_bad_s)
            self._states[(src, dst)] = st
        while t_s >= st.t_next:
            st.bad = not st.bad
            st.t_next += float(st.rng.exponential(self._cfg.mean_bad_s if st.bad else self._cfg.mean_good_s))
        return st.bad

    def link(self, src: str, dst: str, range_m: float, t_s: float) -> Link:
        base = self._base.link(src, dst, range_m, t_s)
        if base.fate != "ok":
            return base
        p = self._cfg.p_loss_bad if self.is_bad(src, dst, t_s) else self._cfg.p_loss_good
        if self._u.next() < p:
            return Link("loss", base.sensed, base.interferes, 0.0)
        return base

    def resolve(self, arrival: object, wire: bytes) -> tuple[str, bytes]:
        raise NotImplementedError("collision-flag channel")
