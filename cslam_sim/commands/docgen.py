"""The key reference of ``docs/scenario.md``, generated from the scenario's pydantic models.

Every key of a scenario file — its dotted path, type, default and description — comes from
the models themselves (``cslam_sim.scenario.Scenario`` and the sections it nests), so the
reference cannot drift from what ``validate`` accepts. Plug-in sections (terrain, plans,
sensors, codec, channel, sound speed, MAC, front-end) are validated through their registry
(``cslam_sim.core.plugins.plugin_field``); every kind registered when the document is made
gets its own table (kinds sharing one model, like the front-ends, share one table).

    python -m cslam_sim.commands.docgen            # rewrite the generated part of docs/scenario.md
    python -m cslam_sim.commands.docgen --check    # exit 1 if it is out of date
    cslam-sim schema --markdown           # print the tables
"""

from __future__ import annotations

import argparse
import json
import sys
import types
import typing
from pathlib import Path
from typing import Any, Union

from pydantic import BaseModel

from cslam_sim.core.plugins import PluginFamily
from pydantic_core import PydanticUndefined

BEGIN = "<!-- BEGIN GENERATED KEYS: python -m cslam_sim.commands.docgen -->"
END = "<!-- END GENERATED KEYS -->"
DOC = Path(__file__).resolve().parents[2] / "docs" / "scenario.md"


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models an annotation may hold (through Optional, Union, list, Annotated)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        family = next((m for m in annotation.__metadata__ if isinstance(m, PluginFamily)), None)
        if family is not None:  # a registry-validated plug-in section: every registered kind
            return family.models()
        return _models_in(typing.get_args(annotation)[0])
    if origin in (Union, types.UnionType, list, tuple, dict) or origin is not None:
        out: list[type[BaseModel]] = []
        for a in typing.get_args(annotation):
            out += [m for m in _models_in(a) if m not in out]
        return out
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return []


def _field_models(field: Any) -> list[type[BaseModel]]:
    """The models a field may hold: a plug-in field's registered models (pydantic keeps a
    top-level ``Annotated``'s markers in ``field.metadata``), else those of its annotation."""
    family = next((m for m in field.metadata if isinstance(m, PluginFamily)), None)
    if family is not None:
        return family.models()
    return _models_in(field.annotation)


def _field_type_name(field: Any) -> str:
    models = _field_models(field)
    if any(isinstance(m, PluginFamily) for m in field.metadata):
        return "section (by `kind`)" if len(models) > 1 else "section"
    return _type_name(field.annotation)


def _is_list(annotation: Any) -> bool:
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _is_list(typing.get_args(annotation)[0])
    if origin in (Union, types.UnionType):
        return any(_is_list(a) for a in typing.get_args(annotation) if a is not type(None))
    return origin is list


def _type_name(annotation: Any) -> str:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        if any(isinstance(m, PluginFamily) for m in annotation.__metadata__):
            return "section (by `kind`)" if len(_models_in(annotation)) > 1 else "section"
        return _type_name(args[0])
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" if isinstance(a, str) else str(a) for a in args)
    if origin in (Union, types.UnionType):
        models = _models_in(annotation)
        if models and all(issubclass(m, BaseModel) for m in models) and len(models) > 1:
            return "section (by `kind`)"
        return " or ".join(_type_name(a) for a in args if a is not type(None)) + \
            (" or null" if type(None) in args else "")
    if origin in (list, tuple):
        inner = ", ".join(_type_name(a) for a in args if a is not Ellipsis)
        return f"list of {inner}" if origin is list else f"[{inner}]"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "section"
    return getattr(annotation, "__name__", str(annotation)).replace("NoneType", "null")


def _default(field: Any) -> str:
    if field.default is not PydanticUndefined:
        value = field.default
    elif field.default_factory is not None:
        try:
            value = field.default_factory()
        except TypeError:
            return "(computed)"
    else:
        return "**required**"
    if isinstance(value, BaseModel):
        return "(the section's defaults)"
    try:
        text = json.dumps(value, default=str)
    except (TypeError, ValueError):
        text = str(value)
    if len(text) > 60:
        if isinstance(value, list) and all(isinstance(v, dict) and "name" in v for v in value):
            return f"{len(value)} item(s): " + ", ".join(f"`{v['name']}`" for v in value)
        return "(see the section below)" if isinstance(value, (dict, list)) else text[:57] + "..."
    return f"`{text}`"


def _kind_of(model: type[BaseModel]) -> str | None:
    f = model.model_fields.get("kind")
    if f is None:
        return None
    args = typing.get_args(f.annotation)
    if typing.get_origin(f.annotation) is typing.Literal and args:
        return str(args[0])
    return str(f.default) if f.default not in (None, PydanticUndefined, "") else None


def _family_of(annotation: Any, metadata: list[Any]) -> PluginFamily | None:
    """The plug-in family marker of a field (top level or inside ``list[...]``)."""
    found = next((m for m in metadata if isinstance(m, PluginFamily)), None)
    if found is not None:
        return found
    for a in (annotation, *typing.get_args(annotation)):
        if typing.get_origin(a) is typing.Annotated:
            found = next((m for m in a.__metadata__ if isinstance(m, PluginFamily)), None)
            if found is not None:
                return found
    return None


def _kind_note(family: PluginFamily, model: type[BaseModel]) -> str:
    """One line on the kinds served by ``model``: shared kinds, aliases (with the values a
    preset alias fixes) and whether it is the default kind."""
    reg = family.registry
    kinds = [k for k in reg.registered() if k in family.allowed() and reg.config(k) is model]
    parts: list[str] = []
    if len(kinds) > 1:
        parts.append("Kinds: " + ", ".join(f"`{k}`" for k in kinds) + " (same keys).")
    aliases = []
    for alias, kind in sorted(reg.aliases().items()):
        if kind in kinds:
            fixed = ", ".join(f"`{k}: {v}`" for k, v in reg.preset(alias).items())
            aliases.append(f"`{alias}` = `{kind}`" + (f" with {fixed}" if fixed else ""))
    if aliases:
        parts.append("Aliases: " + "; ".join(aliases) + ".")
    if family.default_kind in kinds:
        parts.append(f"A section without `kind` is a `{family.default_kind}`.")
    return " ".join(parts)


def _sections(model: type[BaseModel], path: str, out: list[tuple[str, type[BaseModel]]],
              notes: dict[str, str]) -> None:
    out.append((path, model))
    if any(m is model for _, m in out[:-1]):
        return  # documented already: the table says "same keys as ..."
    for name, field in model.model_fields.items():
        sub = f"{path}.{name}" if path else name
        if _is_list(field.annotation):
            sub += "[]"
        models = _field_models(field)
        family = _family_of(field.annotation, field.metadata)
        for m in models:
            kind = _kind_of(m) if len(models) > 1 else None
            at = f"{sub} (kind: {kind})" if kind else sub
            if family is not None:
                notes[at] = _kind_note(family, m)
            _sections(m, at, out, notes)


def _walk() -> tuple[list[tuple[str, type[BaseModel]]], dict[str, str]]:
    from cslam_sim.scenario import Scenario

    out: list[tuple[str, type[BaseModel]]] = []
    notes: dict[str, str] = {}
    _sections(Scenario, "", out, notes)
    return out, notes


def scenario_sections() -> list[tuple[str, type[BaseModel]]]:
    """``(path, model)`` for the scenario and every section it nests, in document order."""
    return _walk()[0]


def documented_keys() -> list[str]:
    """Every dotted key path (``submaps.resolution_m``, ``vehicles[].plan (kind: circle).radius_m``)."""
    return sorted({f"{path}.{name}" if path else name for path, model in scenario_sections()
                   for name in model.model_fields})


def render_scenario_keys() -> str:
    """The markdown tables of every key."""
    lines: list[str] = []
    first: dict[type[BaseModel], str] = {}
    sections, notes = _walk()
    for path, model in sections:
        title = f"`{path}`" if path else "Top level"
        lines += [f"### {title}", ""]
        if model in first:
            lines += [f"Same keys as `{first[model]}` above.", ""]
            continue
        first[model] = path
        doc = (model.__doc__ or "").strip().split("\n\n")[0].replace("``", "`")
        if doc:
            lines += [" ".join(doc.split()), ""]
        if notes.get(path):
            lines += [notes[path], ""]
        lines += ["| key | type | default | meaning |", "|---|---|---|---|"]
        for name, field in model.model_fields.items():
            desc = (field.description or "").replace("``", "`").replace("|", "\\|").replace("\n", " ")
            lines.append(f"| `{name}` | {_field_type_name(field)} | {_default(field)} | {desc} |")
        lines.append("")
    return "\n".join(lines)


def updated_document(text: str) -> str:
    if BEGIN not in text or END not in text:
        raise ValueError(f"{DOC} lacks the markers {BEGIN!r} ... {END!r}")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n\n{render_scenario_keys()}\n{END}{tail}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate the key tables of docs/scenario.md.")
    ap.add_argument("--check", action="store_true", help="exit 1 if docs/scenario.md is out of date")
    ap.add_argument("--doc", type=Path, default=DOC)
    args = ap.parse_args(argv)
    text = args.doc.read_text()
    new = updated_document(text)
    if args.check:
        if new != text:
            print(f"{args.doc} is out of date: run python -m cslam_sim.commands.docgen", file=sys.stderr)
            return 1
        return 0
    args.doc.write_text(new)
    print(f"wrote the key tables of {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
