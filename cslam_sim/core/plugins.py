"""One config style for plug-in families: a scenario field validated through a registry.

A plug-in registers its kind with its parameter model (``REGISTRY.register("kind",
config=Model)``); a scenario field declared as ``plugin_field(REGISTRY)`` accepts a mapping
``{kind: ..., <parameters>}`` (or a bare kind string), resolves aliases through the registry
and validates the rest with the kind's model — at validation time, so a kind registered
later (a plug-in module imported by a user, or a test) is accepted without touching the
scenario model. Errors carry the path inside the section (``beams: must be >= 2``), which
the scenario loader prefixes with the field's own path.

Every family works the same way (terrain, plan, sensor, codec, channel, sound speed, MAC,
front-end):

- a mapping without ``kind`` takes the field's ``default_kind`` (``comms.mac`` → ``csma``);
  without a default kind the ``kind`` is required;
- a bare string is a kind with its defaults (``codec: png``);
- aliases resolve through the registry: a plain alias is a second name of its kind
  (``ge`` → ``gilbert_elliott``); a *preset* alias also fixes parameters of the kind
  (``pca-s`` = ``{kind: pca, third: 0}``), and an explicit conflicting value is an error
  naming that parameter (``third: kind `pca-s` means third 0``). The resolved section
  holds the canonical kind, unless the kind's model lists the alias in its ``kind``
  literal (ID(O)'s ``id``: labels and resolved scenarios keep ``kind: id``);
- ``kinds=`` restricts a field to some of the family's kinds (a ``gilbert_elliott``
  channel's ``base``: protocol or link_matrix); ``scalar=`` lets a bare number stand for
  one parameter of the default kind (``sound_speed: 1480``).
"""

from __future__ import annotations

import typing
from collections.abc import Collection
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, SerializeAsAny, ValidationError

from cslam_sim.core.registry import Registry
from cslam_sim.errors import ConfigError

_BOUND_TYPES = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"),
                "less_than": ("<", "lt"), "less_than_equal": ("<=", "le")}


@dataclass(frozen=True)
class PluginFamily:
    """Marks a scenario field as one plug-in family's section (the docs generator lists the
    registry's kinds for it)."""

    registry: Registry
    kinds: tuple[str, ...] | None = None
    """The kinds this field accepts (``None``: every registered kind)."""
    default_kind: str | None = None
    """The kind of a section written without ``kind``."""

    def allowed(self) -> list[str]:
        """The canonical kinds this field accepts, sorted."""
        return [k for k in self.registry.kinds() if self.kinds is None or k in self.kinds]

    def models(self) -> list[type]:
        """The parameter models of the accepted kinds, in registration order."""
        out: list[type] = []
        for kind in self.registry.registered():
            if self.kinds is not None and kind not in self.kinds:
                continue
            try:
                model = self.registry.config(kind)
            except KeyError:
                continue
            if model not in out:
                out.append(model)
        return out

    def __get_pydantic_json_schema__(self, core_schema: Any, handler: Any) -> dict[str, Any]:
        """JSON Schema of the field: one of the accepted kinds' models (those registered when
        the schema is made), each model in the schema's ``$defs``."""
        variants = [handler(model.__pydantic_core_schema__) for model in self.models()]
        kinds = self.allowed()
        aliases = sorted(a for a, k in self.registry.aliases().items() if k in kinds)
        desc = (f"A {self.registry.family} plug-in: `kind` ({', '.join(kinds + aliases)}) plus that "
                "kind's parameters (see docs/scenario.md)")
        desc += f"; without `kind`: {self.default_kind}." if self.default_kind else "."
        return {"oneOf": variants, "description": desc}


class PluginConfig(BaseModel):
    """Base of every plug-in parameter model: ``kind`` plus the kind's own fields."""

    model_config = ConfigDict(extra="forbid")

    kind: str


def describe_validation_error(err: dict) -> str:
    """One short human message for a pydantic error entry."""
    typ = err.get("type", "")
    ctx = err.get("ctx") or {}
    if typ == "extra_forbidden":
        return "unknown key"
    if typ == "missing":
        return "required field missing"
    if typ in _BOUND_TYPES:
        op, key = _BOUND_TYPES[typ]
        bound = ctx.get(key)
        if isinstance(bound, float) and bound.is_integer():
            bound = int(bound)
        return f"must be {op} {bound}"
    if typ == "union_tag_invalid":
        return f"unknown kind {ctx.get('tag')!r}; expected one of {ctx.get('expected_tags')}"
    if typ == "finite_number":
        return "must be a finite number"
    if typ == "union_tag_not_found":
        return "missing 'kind'"
    msg = str(err.get("msg", "invalid value"))
    return msg.removeprefix("Value error, ")


def _literal_kinds(model: type) -> tuple[Any, ...]:
    """The values of a model's ``kind: Literal[...]`` field (empty if it is not a literal)."""
    field = getattr(model, "model_fields", {}).get("kind")
    if field is None or typing.get_origin(field.annotation) is not typing.Literal:
        return ()
    return typing.get_args(field.annotation)


def _split_path(msg: str) -> tuple[str, str] | None:
    """``("a.b", "what")`` for a nested plug-in's ``"a.b: what"`` message, else ``None``."""
    head, sep, rest = msg.partition(": ")
    return (head, rest) if sep and head and " " not in head else None


def validate_plugin(registry: Registry, value: Any, default_kind: str | None = None,
                    kinds: Collection[str] | None = None, scalar: str | None = None) -> BaseModel:
    """Validate one plug-in section against ``registry``; raises ``ValueError`` whose
    message is ``"<path in section>: <what is wrong>"`` (just ``"<what is wrong>"`` for a
    check of the whole section). ``kinds`` restricts the accepted kinds; with ``scalar``
    a bare number is that parameter of ``default_kind``."""
    allowed = PluginFamily(registry, tuple(kinds) if kinds is not None else None).allowed()
    if isinstance(value, BaseModel):
        kind = getattr(value, "kind", None)
        if isinstance(kind, str) and kind in registry and registry.canonical(kind) in allowed:
            try:
                if isinstance(value, registry.config(kind)):
                    return value  # validated already (as pydantic keeps model instances)
            except KeyError:
                pass
        value = value.model_dump()
    if scalar is not None and default_kind is not None and isinstance(value, (int, float)) \
            and not isinstance(value, bool):
        value = {"kind": default_kind, scalar: value}
    if isinstance(value, str):
        value = {"kind": value}
    if not isinstance(value, dict):
        raise ValueError(f"must be a mapping with a 'kind' (one of {', '.join(allowed)})")  # noqa: TRY004 - pydantic turns ValueError (not TypeError) into a field error
    name = value.get("kind", default_kind)
    if name is None:
        raise ValueError(f"kind: missing; one of {', '.join(allowed)}")
    name = str(name)
    try:
        canonical = registry.canonical(name)
        model = registry.config(canonical)
        if canonical not in allowed:
            raise KeyError(canonical)
    except KeyError:
        known = allowed + sorted(a for a, k in registry.aliases().items() if k in allowed)
        if name in registry:
            raise ValueError(f"kind: {registry.family} kind {name!r} is not accepted here; "
                             f"one of {', '.join(known)}") from None
        raise ValueError(f"kind: unknown {registry.family} kind {name!r}; known: {', '.join(known)}") from None
    fixed = registry.preset(name)
    for key, implied in fixed.items():
        if key in value and value[key] != implied:
            raise ValueError(f"{key}: kind `{name}` means {key} {implied}")
    resolved = name if name in _literal_kinds(model) else canonical
    try:
        return model.model_validate({**value, **fixed, "kind": resolved})
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in err.get("loc", ()))
        msg = describe_validation_error(err)
        nested = _split_path(msg) if err.get("type") == "value_error" else None
        if nested is not None:  # a plug-in section inside this one: join the paths
            loc = f"{loc}.{nested[0]}" if loc else nested[0]
            msg = nested[1]
        if not loc:
            raise ValueError(msg) from None
        raise ValueError(f"{loc}: {msg}") from None


def plugin_error(where: str, exc: ValueError) -> ConfigError:
    """The ``ConfigError`` of a :func:`validate_plugin` error for the section at ``where``
    (``codec`` + ``third: ...`` → ``codec.third``)."""
    nested = _split_path(str(exc))
    if nested is None:
        return ConfigError(where, str(exc))
    return ConfigError(f"{where}.{nested[0]}", nested[1])


def plugin_field(registry: Registry, default_kind: str | None = None,
                 kinds: Collection[str] | None = None, scalar: str | None = None) -> Any:
    """The annotated type of a scenario field holding one ``registry`` plug-in's config
    (``default_kind``, ``kinds`` and ``scalar``: see :func:`validate_plugin`)."""
    restrict = tuple(kinds) if kinds is not None else None
    return Annotated[
        SerializeAsAny[BaseModel],
        BeforeValidator(lambda v: validate_plugin(registry, v, default_kind, restrict, scalar)),
        PluginFamily(registry, restrict, default_kind),
    ]
