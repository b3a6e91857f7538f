"""The ``codec:`` section (docs/scenario.md#codec-kinds-and-labels): kinds, aliases, labels,
defaults, errors."""

from __future__ import annotations

import pytest

from cslam_sim.codecs.base import CODECS
from cslam_sim.codecs.config import (
    CODEC_ALIASES,
    CODEC_KINDS,
    build_codec,
    codec_label,
    codec_method,
    codec_param,
    default_codec_config,
    parse_codec_config,
)
from cslam_sim.errors import ConfigError
from cslam_sim.scenario import scenario_schema

LABELS = [
    ({"kind": "png"}, "png", "png", ""),
    ({"kind": "jpeg", "quality": 30}, "jpeg", "jpeg", ""),
    ({"kind": "jpeg2000", "ratio": 17}, "jpeg2000", "jpeg2000", ""),
    ({"kind": "sgp", "inducing": 40}, "sgp", "sgp", ""),
    ({"kind": "quadtree", "threshold_m": 7}, "quadtree", "quadtree", ""),
    ({"kind": "pca", "third": 0}, "pca-s", "pca", "0"),
    ({"kind": "pca", "third": "all"}, "pca-f", "pca", "all"),
    ({"kind": "pca", "third": 15}, "pca-15", "pca", "15"),
    ({"kind": "pca", "third": "all", "variant": "smooth"}, "pca-f-smooth", "pca-smooth", "all"),
    ({"kind": "pca", "third": "all", "variant": "plus1"}, "pca-f-plus1", "pca-plus1", "all"),
    ({"kind": "pca", "third": 0, "variant": "plus1"}, "pca-s-plus1", "pca-plus1", "0"),
    ({"kind": "pca", "third": 20, "variant": "smooth"}, "pca-20-smooth", "pca-smooth", "20"),
    ({"kind": "pca-s"}, "pca-s", "pca", "0"),
    ({"kind": "pca-f", "variant": "plus1"}, "pca-f-plus1", "pca-plus1", "all"),
    ({"kind": "ido"}, "ido", "ido", "all"),
    ({"kind": "ido", "orientations": 20}, "ido-20", "ido", "20"),
    ({"kind": "id"}, "id", "ido", "0"),
]


@pytest.mark.parametrize("cfg,label,method,param", LABELS, ids=[x[1] + "/" + x[0]["kind"] for x in LABELS])
def test_labels_methods_params(cfg: dict, label: str, method: str, param: str) -> None:
    """The labels of docs/scenario.md and the codecs.csv method/param columns; the built codec carries
    the same label."""
    assert codec_label(cfg) == label
    assert codec_method(cfg) == method
    assert codec_param(cfg) == param
    assert build_codec(cfg).label == label


def test_aliases_map_to_canonical_parameters() -> None:
    assert parse_codec_config({"kind": "pca-s"}).model_dump() == \
        parse_codec_config({"kind": "pca", "third": 0}).model_dump()
    assert parse_codec_config({"kind": "pca-f"}).model_dump() == \
        parse_codec_config({"kind": "pca", "third": "all"}).model_dump()
    assert parse_codec_config({"kind": "id"}).orientations == 0
    assert set(CODEC_ALIASES) == {"pca-s", "pca-f", "id"}


@pytest.mark.parametrize("kind", list(CODEC_KINDS) + list(CODEC_ALIASES))
def test_default_config_of_every_kind(kind: str) -> None:
    """``--set codec.kind=X`` installs X's defaults; each builds a registered codec."""
    cfg = default_codec_config(kind)
    assert CODECS.canonical(cfg.kind) == CODECS.canonical(CODEC_ALIASES.get(kind, kind))
    codec = build_codec(cfg)
    assert codec.label == codec_label(cfg)
    assert isinstance(codec.codec_id, int) and 0 <= codec.codec_id < 256


def test_codec_ids_are_unique() -> None:
    ids = [build_codec(k).codec_id for k in CODEC_KINDS]
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize("data,where", [
    ({"kind": "zip"}, "codec.kind"),
    ({"kind": "png", "step_m": 0}, "codec.step_m"),
    ({"kind": "png", "stepm": 0.1}, "codec.stepm"),
    ({"kind": "jpeg", "quality": 101}, "codec.quality"),
    ({"kind": "jpeg2000", "ratio": 0.5}, "codec.ratio"),
    ({"kind": "sgp", "inducing": 0}, "codec.inducing"),
    ({"kind": "quadtree", "threshold_m": -1}, "codec.threshold_m"),
    ({"kind": "pca", "variant": "fancy"}, "codec.variant"),
    ({"kind": "pca", "third": -3}, "codec"),
    ({"kind": "pca-s", "third": 5}, "codec.third"),
    ({"kind": "pca-f", "third": 0}, "codec.third"),
    ({"kind": "id", "orientations": 3}, "codec.orientations"),
])
def test_bad_input_names_the_field(data: dict, where: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_codec_config(data)
    assert err.value.where == where


def test_preset_conflict_message_names_the_alias() -> None:
    """An alias preset fixes its parameter: the same value is accepted, another is an error
    saying what the alias means."""
    assert parse_codec_config({"kind": "pca-s", "third": 0}).third == 0
    assert parse_codec_config({"kind": "id", "orientations": 0}).label == "id"
    with pytest.raises(ConfigError) as err:
        parse_codec_config({"kind": "pca-s", "third": 1})
    assert (err.value.where, err.value.message) == ("codec.third", "kind `pca-s` means third 0")


def test_json_schema_has_a_description_for_every_field() -> None:
    """The scenario schema's ``codec`` is one of every registered codec's models, each field
    described and no extra keys."""
    schema = scenario_schema()
    variants = [schema["$defs"][v["$ref"].rsplit("/", 1)[-1]] if "$ref" in v else v
                for v in schema["properties"]["codec"]["oneOf"]]
    titles = set()
    for model in variants:
        props = model["properties"]
        assert props and all("description" in p for p in props.values()), model["title"]
        assert model.get("additionalProperties") is False
        titles.add(model["title"])
    assert titles == {type(default_codec_config(k)).__name__ for k in CODECS.kinds()}
