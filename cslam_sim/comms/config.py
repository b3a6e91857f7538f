"""Parameters of the acoustic network: the scenario's ``comms:`` section (docs/comms.md).

One pydantic v2 model per plug-in kind (channel, MAC, sound speed), each registered with
its kind in ``CHANNELS`` / ``MACS`` / ``SOUND_SPEEDS`` (``base.py``; the registrations are in
``channel.py``, ``channel_snr.py`` and ``mac.py``) and validated through that registry
(``cslam_sim.core.plugins.plugin_field``), every field with a description so the JSON
Schema documents itself. Kinds default to ``protocol`` (channel), ``csma`` (MAC), ``fixed``
(sound speed; a bare number is a fixed speed) and ``protocol`` (a ``gilbert_elliott``
channel's ``base``, protocol or link_matrix). Defaults reproduce
the ID(O) paper's UnetStack case study (Section VIII-C): 200 bps, p_detection =
p_decoding = 0.8, c = 1500 m/s, a ~7 km link inside the communication range.

``comms.modem.preset`` names a real modem profile (``MODEM_PRESETS``, sources in
docs/comms.md): it fills the modem keys it knows (rate, preamble, powers; control frames
too) and, for the ``snr`` channel, the band and source level; any key given explicitly
in the scenario wins over the preset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from cslam_sim.comms.base import CHANNELS, MACS, SOUND_SPEEDS
from cslam_sim.core.plugins import plugin_field


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


# --------------------------------------------------------------------------- sound speed
class FixedSoundSpeed(_Model):
    kind: Literal["fixed"] = "fixed"
    speed_mps: float = Field(1500.0, gt=1000.0, lt=2000.0, description="Sound speed (m/s).")


class MackenzieSoundSpeed(_Model):
    kind: Literal["mackenzie"] = "mackenzie"
    temperature_c: float = Field(10.0, ge=-2.0, le=30.0, description="Water temperature (deg C).")
    salinity_ppt: float = Field(35.0, ge=25.0, le=40.0, description="Salinity (parts per thousand).")
    depth_m: float = Field(100.0, ge=0.0, le=8000.0, description="Depth used in Mackenzie (m).")


SoundSpeedConfig = plugin_field(SOUND_SPEEDS, default_kind="fixed", scalar="speed_mps")
"""``comms.channel.sound_speed``: a ``SOUND_SPEEDS`` kind; a bare number
(``--set comms.channel.sound_speed=1480``) is a fixed speed."""


# --------------------------------------------------------------------------- channels
class _ChannelBase(_Model):
    sound_speed: SoundSpeedConfig = Field(  # type: ignore[valid-type]
        default_factory=FixedSoundSpeed,
        description="Sound speed: fixed, or Mackenzie (1981) from temperature, salinity, depth.",
    )


class IdealChannelConfig(_ChannelBase):
    """Infinite rate, no loss, no delay: what the codec alone costs (paper VIII-B)."""

    kind: Literal["ideal"] = "ideal"


class _RangeFields(_ChannelBase):
    comm_range_m: float = Field(
        8000.0, gt=0.0, description="Rc: frames from within this range decode with p_detection*p_decoding."
    )
    detection_range_m: float = Field(
        9000.0, gt=0.0, description="Rd: frames from within this range are detected (carrier sense, energy)."
    )
    interference_range_m: float = Field(
        10000.0, gt=0.0, description="Ri: overlapping frames from within this range collide."
    )

    @model_validator(mode="after")
    def _ordered(self) -> _RangeFields:
        if not self.comm_range_m <= self.detection_range_m <= self.interference_range_m:
            raise ValueError("need comm_range_m <= detection_range_m <= interference_range_m")
        return self


class ProtocolChannelConfig(_RangeFields):
    """UnetStack ProtocolChannelModel semantics (the default)."""

    kind: Literal["protocol"] = "protocol"
    p_detection: float = Field(0.8, ge=0.0, le=1.0, description="Probability a frame in Rc is detected.")
    p_decoding: float = Field(0.8, ge=0.0, le=1.0, description="Probability a detected frame decodes.")


class LinkProbabilities(_Model):
    src: str = Field(..., description="Transmitting node name.")
    dst: str = Field(..., description="Receiving node name.")
    p_detection: float = Field(..., ge=0.0, le=1.0, description="Detection probability on src->dst.")
    p_decoding: float = Field(..., ge=0.0, le=1.0, description="Decoding probability on src->dst.")


class LinkMatrixChannelConfig(_RangeFields):
    """Per ordered pair detection/decoding probabilities (asymmetric links, as measured at sea)."""

    kind: Literal["link_matrix"] = "link_matrix"
    links: list[LinkProbabilities] = Field(
        default_factory=list, description="Ordered links src->dst with their own probabilities."
    )
    symmetric: bool = Field(False, description="If true, a listed src->dst also sets dst->src (unless listed).")
    default_p_detection: float = Field(0.8, ge=0.0, le=1.0, description="p_detection of unlisted links.")
    default_p_decoding: float = Field(0.8, ge=0.0, le=1.0, description="p_decoding of unlisted links.")


BaseLossChannelConfig = plugin_field(CHANNELS, default_kind="protocol", kinds=("protocol", "link_matrix"))
"""A ``gilbert_elliott`` channel's ``base``: a protocol or link_matrix channel."""


class GilbertElliottChannelConfig(_ChannelBase):
    """Bursty losses: a two-state (good/bad) continuous-time Markov chain per ordered link,
    applied on top of a protocol or link_matrix channel."""

    kind: Literal["gilbert_elliott"] = "gilbert_elliott"
    base: BaseLossChannelConfig = Field(  # type: ignore[valid-type]
        default_factory=ProtocolChannelConfig, description="Underlying channel (protocol or link_matrix)."
    )
    mean_good_s: float = Field(120.0, gt=0.0, description="Mean sojourn in the good state (s).")
    mean_bad_s: float = Field(30.0, gt=0.0, description="Mean sojourn in the bad state (s).")
    p_loss_good: float = Field(0.0, ge=0.0, le=1.0, description="Extra frame loss probability when good.")
    p_loss_bad: float = Field(0.9, ge=0.0, le=1.0, description="Extra frame loss probability when bad.")


class SnrChannelConfig(_ChannelBase):
    """Passive sonar equation SNR = SL - TL - NL, interference as noise (SINR), BER curve."""

    kind: Literal["snr"] = "snr"
    source_level_db: float = Field(170.0, description="Source level (dB re 1 uPa @ 1 m).")
    spreading_k: float = Field(1.5, ge=1.0, le=2.0, description="Spreading factor (1 cyl., 1.5 practical, 2 sph.).")
    absorption: Literal["thorp", "francois_garrison"] = Field("thorp", description="Absorption model.")
    frequency_khz: float = Field(10.0, gt=0.0, le=200.0, description="Carrier (centre) frequency (kHz).")
    bandwidth_hz: float = Field(4000.0, gt=0.0, description="Receiver bandwidth (Hz).")
    shipping: float = Field(0.5, ge=0.0, le=1.0, description="Shipping activity 0..1 (Coates).")
    wind_mps: float = Field(0.0, ge=0.0, le=40.0, description="Wind speed (m/s) for surface noise.")
    temperature_c: float = Field(10.0, ge=-2.0, le=30.0, description="Temperature for Francois-Garrison (deg C).")
    salinity_ppt: float = Field(35.0, ge=0.0, le=45.0, description="Salinity for Francois-Garrison (ppt).")
    depth_m: float = Field(100.0, ge=0.0, le=8000.0, description="Depth for Francois-Garrison (m).")
    ph: float = Field(8.0, ge=7.0, le=9.0, description="pH for Francois-Garrison.")
    modulation: Literal["bpsk", "bfsk"] = Field(
        "bpsk", description="bpsk (coherent) or bfsk (non-coherent) BER curve."
    )
    fading: Literal["awgn", "rayleigh", "rician"] = Field("awgn", description="Average BER over this fading.")
    rician_k: float = Field(10.0, ge=0.0, description="Rician K factor (linear), fading=rician only.")
    detection_threshold_db: float = Field(
        0.0, description="Minimum in-band SNR (dB) for a frame to be detected at all."
    )


ChannelConfig = plugin_field(CHANNELS, default_kind="protocol")
"""``comms.channel``: a ``CHANNELS`` kind (default ``protocol``)."""


# --------------------------------------------------------------------------- modem presets
@dataclass(frozen=True)
class ModemPreset:
    """A real modem (or standard) as the simulator's modem and ``snr`` channel keys.

    ``data_rate_bps`` is an operational rate (what a link sustains in the field, packet
    overhead included), not the datasheet maximum. docs/comms.md gives every figure's
    source and marks the ones chosen conservatively where no public figure was found."""

    label: str
    data_rate_bps: float
    preamble_s: float
    frequency_khz: float
    """Centre of the band (kHz)."""
    bandwidth_hz: float
    source_level_db: float
    """dB re 1 uPa @ 1 m."""
    modulation: Literal["bpsk", "bfsk"]
    tx_power_w: float
    rx_power_w: float
    idle_power_w: float

    def modem_keys(self) -> dict[str, float]:
        """The ``comms.modem`` keys this preset sets (data frames)."""
        return {
            "data_rate_bps": self.data_rate_bps,
            "preamble_s": self.preamble_s,
            "tx_power_w": self.tx_power_w,
            "rx_power_w": self.rx_power_w,
            "idle_power_w": self.idle_power_w,
        }

    def snr_channel_keys(self) -> dict[str, Any]:
        """The ``comms.channel`` keys this preset sets when the channel is ``snr``."""
        return {
            "frequency_khz": self.frequency_khz,
            "bandwidth_hz": self.bandwidth_hz,
            "source_level_db": self.source_level_db,
            "modulation": self.modulation,
        }


MODEM_PRESETS: dict[str, ModemPreset] = {
    # WHOI Micro-Modem, FH-FSK packet (rate 0): 80 bps in a 4 kHz band at 25 kHz (band A).
    "whoi_micromodem_fsk": ModemPreset(
        "WHOI Micro-Modem FH-FSK", 80.0, 0.3, 25.0, 4000.0, 185.0, "bfsk", 50.0, 0.3, 0.08
    ),
    # WHOI Micro-Modem, PSK rate 6 packet (~490 bps burst rate) in a 5 kHz band at 25 kHz.
    "whoi_micromodem_psk": ModemPreset(
        "WHOI Micro-Modem PSK (rate 6)", 490.0, 0.3, 25.0, 5000.0, 185.0, "bpsk", 50.0, 0.3, 0.08
    ),
    # Teledyne Benthos ATM-925 (LF band 9-14 kHz), robust MFSK at 800 bps.
    "benthos_atm925": ModemPreset(
        "Teledyne Benthos ATM-925 (LF)", 800.0, 0.5, 11.5, 5000.0, 180.0, "bfsk", 40.0, 0.7, 0.1
    ),
    # EvoLogics S2C R 18/34 (18-34 kHz), 1 kbps sustained of the 13.9 kbps maximum.
    "evologics_s2cr_18_34": ModemPreset(
        "EvoLogics S2C R 18/34", 1000.0, 0.2, 26.0, 16000.0, 178.0, "bpsk", 35.0, 1.3, 0.01
    ),
    # JANUS (NATO STANAG 4748): FH-BFSK, 13 tone pairs in 9.44-13.6 kHz, 80 bps.
    "janus": ModemPreset(
        "JANUS (STANAG 4748)", 80.0, 0.2, 11.52, 4160.0, 180.0, "bfsk", 40.0, 0.7, 0.1
    ),
}
"""Named modem profiles for ``comms.modem.preset`` (figures and sources: docs/comms.md)."""

PresetName = Literal[
    "whoi_micromodem_fsk", "whoi_micromodem_psk", "benthos_atm925", "evologics_s2cr_18_34", "janus"
]


def _apply_modem_preset(modem: dict[str, Any]) -> dict[str, Any]:
    """``modem`` with its preset's keys filled in where not given explicitly."""
    name = modem.get("preset")
    preset = MODEM_PRESETS.get(name) if isinstance(name, str) else None
    if preset is None:
        return modem  # no preset, or an unknown name the field validation reports
    out = {**preset.modem_keys(), **modem}
    control = out.get("control")
    if control is None or isinstance(control, dict):
        # control frames use the same modulation: rate and preamble from the preset, size as
        # the default control frame unless given
        out["control"] = {
            "data_rate_bps": preset.data_rate_bps,
            "preamble_s": preset.preamble_s,
            "max_frame_bytes": _control_default().max_frame_bytes,
            **(control or {}),
        }
    return out



# --------------------------------------------------------------------------- modem
class FrameTypeConfig(_Model):
    """Rate and size of one frame type (UnetStack HalfDuplexModem style)."""

    data_rate_bps: float = Field(200.0, gt=0.0, description="Bit rate of this frame type (bit/s).")
    preamble_s: float = Field(0.2, ge=0.0, description="Preamble/detection time before the bits (s).")
    header_bytes: int = Field(
        8, ge=8, le=64, description="Modem header on air: src, dst, type, flags and the CRC-32 (bytes)."
    )
    max_frame_bytes: int = Field(
        512, ge=24, le=65535, description="Largest frame on air, header included (bytes)."
    )


def _control_default() -> FrameTypeConfig:
    return FrameTypeConfig(max_frame_bytes=64)


class ModemConfig(FrameTypeConfig):
    """Half-duplex modem. Top-level rate/size fields describe data frames."""

    preset: PresetName | None = Field(
        None,
        description="A real modem profile (whoi_micromodem_fsk, whoi_micromodem_psk, benthos_atm925, "
        "evologics_s2cr_18_34, janus): sets data_rate_bps, preamble_s, the powers and the control "
        "frames' rate and preamble (and, for the snr channel, band and source level); keys given "
        "explicitly override it. See docs/comms.md for the figures and their sources.",
    )
    control: FrameTypeConfig = Field(
        default_factory=_control_default, description="Control frames (ACKs): own rate and size."
    )
    queue_limit_frames: int = Field(256, ge=1, description="Transmit queue bound (frames).")
    drop_policy: Literal["drop_tail", "drop_head"] = Field(
        "drop_tail", description="When the queue is full: refuse the new frame, or drop the oldest."
    )
    tx_power_w: float = Field(20.0, ge=0.0, description="Electrical power while transmitting (W).")
    rx_power_w: float = Field(1.0, ge=0.0, description="Power while receiving a detected frame (W).")
    idle_power_w: float = Field(0.1, ge=0.0, description="Power while idle/listening (W).")

    @model_validator(mode="before")
    @classmethod
    def _preset_defaults(cls, data: Any) -> Any:
        return _apply_modem_preset(data) if isinstance(data, dict) else data

    @model_serializer(mode="wrap")
    def _omit_unset_preset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Without a preset the dump has no ``preset`` key: resolved scenarios (and their
        hashes) stay what they were before presets existed."""
        out = handler(self)
        if self.preset is None:
            out.pop("preset", None)
        return out


# --------------------------------------------------------------------------- MAC
class CsmaConfig(_Model):
    kind: Literal["csma"] = "csma"
    backoff_min_s: float = Field(0.5, ge=0.0, description="Smallest random backoff after a busy sense (s).")
    backoff_max_s: float = Field(5.0, ge=0.0, description="Largest random backoff after a busy sense (s).")
    max_attempts: int = Field(30, ge=1, description="Busy senses before transmitting anyway.")
    initial_backoff_max_s: float = Field(
        0.0, ge=0.0,
        description="Random wait, uniform in [0, this] (s), before the first carrier sense of a data "
        "frame: nodes that become ready at the same instant (e.g. vehicles closing submaps on the same "
        "ping) would otherwise all sense an idle channel and collide at the receiver. 0 = plain CSMA.",
    )

    @model_validator(mode="after")
    def _ordered(self) -> CsmaConfig:
        if self.backoff_max_s < self.backoff_min_s:
            raise ValueError("backoff_max_s must be >= backoff_min_s")
        return self


class AlohaConfig(_Model):
    kind: Literal["aloha"] = "aloha"


class TdmaSlot(_Model):
    """One slot of a TDMA cycle: whose it is and which frames it must hold."""

    node: str = Field(..., description="Node (vehicle name) that owns the slot.")
    frames: Literal["data", "control"] = Field(
        "data", description="data: sized for the longest data or control frame; control: for the "
        "longest control frame only (a node that only acknowledges, e.g. the server under ARQ).")


class TdmaConfig(_Model):
    kind: Literal["tdma"] = "tdma"
    guard_s: float | None = Field(
        None, ge=0.0, description="Guard time per slot (s); null = max_range_m / sound speed."
    )
    max_range_m: float | Literal["auto"] = Field(
        10000.0, description="Largest transmitter-to-receiver distance the guard covers (m); auto = "
        "the largest the scenario's plans allow between a sender and the nodes it sends to, plus "
        "range_margin_m (resolved when the scenario is loaded).")
    range_margin_m: float = Field(
        100.0, ge=0.0, description="With max_range_m: auto, added to the largest horizontal distance the plans allow, "
        "to cover depth differences and the vehicles' departures from their plans beyond two "
        "turning radii (m).")
    slots: Literal["all", "auto"] | list[TdmaSlot] = Field(
        "all", description="all: one data slot per node in node order; auto: one slot per node that "
        "sends, in node order (clients: data; the server: control under link arq, data if it sends "
        "products), resolved when the scenario is loaded; or an explicit list of slots.")

    @model_validator(mode="after")
    def _positive_range(self) -> TdmaConfig:
        if isinstance(self.max_range_m, float) and not self.max_range_m > 0:
            raise ValueError("max_range_m must be > 0 or auto")
        if isinstance(self.slots, list):
            names = [s.node for s in self.slots]
            if not names or len(set(names)) != len(names):
                raise ValueError("slots: one slot per node, at least one")
        return self


MacConfig = plugin_field(MACS, default_kind="csma")
"""``comms.mac``: a ``MACS`` kind (default ``csma``)."""


# --------------------------------------------------------------------------- link
class LinkConfig(_Model):
    mode: Literal["none", "arq", "erasure"] = Field(
        "none", description="none: lose a message if any frame is lost; arq: selective repeat; erasure: RS(n,k)."
    )
    max_retries: int = Field(3, ge=0, le=100, description="ARQ retransmission rounds after the first.")
    extra: float = Field(0.5, ge=0.0, le=10.0, description="Erasure parity fraction: n = k + ceil(extra*k).")
    ack_timeout_s: float | None = Field(
        None, gt=0.0, description="ARQ ACK wait after a round (s); null = from range, ACK airtime and MAC."
    )
    reassembly_timeout_s: float = Field(
        3600.0, gt=0.0, description="A partial message is discarded this long after its first frame (s)."
    )
    max_overtakes: int | None = Field(
        None, ge=0, le=1000,
        description="ARQ: how many higher-priority messages may go ahead of one waiting message; "
        "then it takes the next turn (0 = first come, first served). null = strict priority: a "
        "steady stream of higher-priority messages can hold the others back for good.",
    )


# --------------------------------------------------------------------------- section
class CommsConfig(_Model):
    """The scenario's ``comms:`` section (docs/comms.md)."""

    channel: ChannelConfig = Field(default_factory=ProtocolChannelConfig, description="Channel model.")  # type: ignore[valid-type]
    modem: ModemConfig = Field(default_factory=ModemConfig, description="Half-duplex modem.")
    mac: MacConfig = Field(default_factory=CsmaConfig, description="Medium access control.")  # type: ignore[valid-type]
    link: LinkConfig = Field(default_factory=LinkConfig, description="Fragmentation and reliability.")
    map_loss: float = Field(
        0.0, ge=0.0, le=1.0, description="Probability a droppable submap is dropped before the link layer."
    )

    @model_validator(mode="before")
    @classmethod
    def _preset_channel_defaults(cls, data: Any) -> Any:
        """A modem preset also sets the snr channel's band and source level (unless given)."""
        if not isinstance(data, dict):
            return data
        modem, channel = data.get("modem"), data.get("channel")
        if isinstance(channel, str):
            channel = {"kind": channel}  # a bare kind (``channel: snr``)
        name = modem.get("preset") if isinstance(modem, dict) else None
        preset = MODEM_PRESETS.get(name) if isinstance(name, str) else None
        if preset is None or not isinstance(channel, dict) or channel.get("kind") != "snr":
            return data
        return {**data, "channel": {**preset.snr_channel_keys(), **channel}}
