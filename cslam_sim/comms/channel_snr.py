"""The ``snr`` channel: passive sonar equation, interference as noise, BER -> bit errors.

SNR = SL - TL(R, f) - (NL(f) + 10 log10 B)  [dB], TL = k 10 log10 R + R_km a(f) with a from
Thorp or Francois-Garrison, NL from Coates/Stojanovic (``acoustics.py``). A frame whose
SNR is below ``detection_threshold_db`` is not detected (cause ``out_of_range``). At the
end of a reception the interference of every overlapping frame is added to the noise; the
SINR is the minimum over the reception (worst instant of the overlap sweep). If the SINR
falls below the detection threshold the frame is lost as a ``collision``; otherwise
Eb/N0 = SINR * B / rate gives the BER of the modulation/fading curve, and that many bit
errors (binomial count, uniform positions) are flipped in the frame bytes. The receiver's
CRC-32 then catches them (cause ``crc``): PER = 1 - (1 - BER)^bits emerges from the bytes.
Draws: stream ``comms/channel``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from cslam_sim.comms.acoustics import (
    bit_error_rate,
    francois_garrison_db_per_km,
    noise_psd_db,
    thorp_db_per_km,
)
from cslam_sim.comms.base import CHANNELS, Link, RngFactory
from cslam_sim.comms.channel import sound_speed_mps
from cslam_sim.comms.config import SnrChannelConfig

_IGNORE_BELOW_DB = -20.0
"""Frames weaker than the noise by more than this do not count as interference."""


@CHANNELS.register("snr", config=SnrChannelConfig)
class SnrChannel:
    kind = "snr"
    uses_sinr = True

    def __init__(self, cfg: SnrChannelConfig, nodes: list[str], rng: RngFactory) -> None:
        self.cfg = cfg
        self.sound_speed_mps = sound_speed_mps(cfg.sound_speed)
        self._rng = rng("comms/channel")
        if cfg.absorption == "thorp":
            self.absorption_db_per_km = thorp_db_per_km(cfg.frequency_khz)
        else:
            self.absorption_db_per_km = francois_garrison_db_per_km(
                cfg.frequency_khz, cfg.temperature_c, cfg.salinity_ppt, cfg.depth_m, cfg.ph
            )
        self.noise_db = noise_psd_db(cfg.frequency_khz, cfg.shipping, cfg.wind_mps) + 10.0 * math.log10(
            cfg.bandwidth_hz
        )
        self._noise = 10.0 ** (self.noise_db / 10.0)
        self.frame_rates_bps: dict[str, float] = {"data": 200.0, "control": 200.0}
        """Bit rate per frame kind; the network sets it from the modem config."""
        self._ber = lru_cache(maxsize=4096)(self._ber_uncached)

    def snr_db(self, range_m: float) -> float:
        """In-band SNR (dB) at ``range_m`` without interference."""
        d = max(range_m, 1.0)
        tl = self.cfg.spreading_k * 10.0 * math.log10(d) + self.absorption_db_per_km * d / 1000.0
        return self.cfg.source_level_db - tl - self.noise_db

    def link(self, src: str, dst: str, range_m: float, t_s: float) -> Link:
        snr = self.snr_db(range_m)
        detected = snr >= self.cfg.detection_threshold_db
        interferes = snr >= _IGNORE_BELOW_DB
        power = self._noise * 10.0 ** (snr / 10.0)
        return Link("ok" if detected else "out_of_range", detected, interferes, power)

    def _ber_uncached(self, ebn0_centi_db: int) -> float:
        return bit_error_rate(self.cfg.modulation, self.cfg.fading, ebn0_centi_db / 100.0, self.cfg.rician_k)

    def sinr_db(self, arrival: object) -> float:
        """Minimum SINR (dB) over ``arrival``'s reception."""
        a = arrival
        events: list[tuple[float, int, float]] = []
        for b in a.overlaps or ():  # type: ignore[attr-defined]
            if not b.link.interferes:
                continue
            events.append((max(b.start, a.start), 1, b.link.power))  # type: ignore[attr-defined]
            events.append((min(b.end, a.end), 0, -b.link.power))  # type: ignore[attr-defined]
        events.sort()
        level = peak = 0.0
        for _t, _kind, dp in events:
            level += dp
            peak = max(peak, level)
        return 10.0 * math.log10(a.link.power / (self._noise + peak))  # type: ignore[attr-defined]

    def bit_errors(self, wire: bytes, ber: float) -> bytes:
        """``wire`` with Binomial(bits, ber) uniformly placed bit flips."""
        bits = 8 * len(wire)
        n_err = int(self._rng.binomial(bits, min(max(ber, 0.0), 1.0)))
        if n_err == 0:
            return wire
        pos = self._rng.choice(bits, size=n_err, replace=False)
        arr = np.frombuffer(wire, dtype=np.uint8).copy()
        np.bitwise_xor.at(arr, pos // 8, (1 << (pos % 8)).astype(np.uint8))
        return arr.tobytes()

    def resolve(self, arrival: object, wire: bytes) -> tuple[str, bytes]:
        sinr = self.sinr_db(arrival)
        if sinr < self.cfg.detection_threshold_db:
            return "collision", wire
        rate = self.frame_rates_bps[arrival.frame.kind]  # type: ignore[attr-defined]
        ebn0_db = sinr + 10.0 * math.log10(self.cfg.bandwidth_hz / rate)
        ber = self._ber(round(ebn0_db * 100.0))
        return "ok", self.bit_errors(wire, ber)
