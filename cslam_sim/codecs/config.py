"""The scenario's ``codec:`` section (docs/scenario.md#codec-kinds-and-labels): each codec
registers its kind with its parameter model in ``CODECS`` (``@CODECS.register("png",
config=PngParams)``), ``CodecConfig`` validates the section through that registry, and the
helpers here turn it into a codec (``build_codec``), a label (``codec_label``) and the
``codecs.csv`` method/param columns (``codec_method``, ``codec_param``).

Aliases (docs/scenario.md#codec-kinds-and-labels) are registry presets: ``kind: pca-s`` =
``{kind: pca, third: 0}``, ``kind: pca-f`` = ``{kind: pca, third: all}``, ``kind: id`` =
ID(O) with ``orientations: 0`` (a conflicting explicit value is an error naming it).
``default_codec_config(kind)`` is what ``--set codec.kind=X`` uses: X's defaults replace
the whole section.

Importing this module registers every codec in ``CODECS``.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

# register the codecs, in the paper's Table I order (the order docs/scenario.md lists them in)
from cslam_sim.codecs import png, jpeg, jpeg2000, sgp, quadtree, pca, ido  # noqa: F401  # isort: skip
from cslam_sim.codecs.base import CODECS, Codec
from cslam_sim.codecs.ido import IdoParams
from cslam_sim.codecs.pca import PcaParams
from cslam_sim.core.plugins import plugin_error, plugin_field, validate_plugin

CodecConfig = plugin_field(CODECS)
"""The ``codec:`` section: ``kind`` plus that codec kind's parameters."""

CODEC_KINDS: tuple[str, ...] = ("png", "jpeg", "jpeg2000", "sgp", "quadtree", "pca", "ido")
"""The shipped canonical kinds, in the paper's Table I order (``CODECS.kinds()`` lists every
registered one)."""


def codec_aliases() -> dict[str, str]:
    """Every codec alias (``pca-s``, ``pca-f``, ``id``, ...) with the kind it names."""
    return CODECS.aliases()


CODEC_ALIASES: dict[str, str] = codec_aliases()
"""The shipped aliases, as registered when this module was imported."""


def parse_codec_config(data: Any, where: str = "codec") -> BaseModel:
    """Validate a mapping or a kind string (or pass a model through); errors name the field
    path (``codec.third``)."""
    try:
        return validate_plugin(CODECS, data)
    except ValueError as exc:
        raise plugin_error(where, exc) from None


def default_codec_config(kind: str) -> BaseModel:
    """The defaults of ``kind`` (or an alias): what ``--set codec.kind=X`` installs."""
    return parse_codec_config({"kind": kind}, "codec")


def build_codec(cfg: Any) -> Codec:
    """A codec instance for a ``CodecConfig`` (or a mapping / kind string)."""
    params = parse_codec_config(cfg)
    return CODECS.get(params.kind)(params)


def codec_label(cfg: Any) -> str:
    """The codec label reported in metrics.json and codecs.csv (``png``, ``pca-f-plus1``, ``ido-20``, ...)."""
    params = parse_codec_config(cfg)
    label = getattr(params, "label", None)
    return str(label) if label is not None else params.kind


def codec_method(cfg: Any) -> str:
    """``codecs.csv`` ``method``: the kind, or ``pca-smooth`` / ``pca-plus1``."""
    params = parse_codec_config(cfg)
    if isinstance(params, PcaParams):
        return params.method
    return "ido" if isinstance(params, IdoParams) else params.kind


def codec_param(cfg: Any) -> str:
    """``codecs.csv`` ``param``: third coefficients / orientations (int or ``all``), else
    empty."""
    params = parse_codec_config(cfg)
    if isinstance(params, PcaParams):
        return str(params.third)
    if isinstance(params, IdoParams):
        return str(params.orientations)
    return ""
