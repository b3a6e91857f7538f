"""A small explicit plug-in registry keyed by the YAML ``kind:`` string.

Each plug-in family (terrain, sensor, product, codec, channel, mac, frontend, ...) owns one
``Registry`` in its package; adding a plug-in is one module plus one
``@REGISTRY.register("kind", config=ParamsModel)``. A plug-in registers its kind together
with its validated parameter model (:meth:`Registry.config`), so a scenario section can be
validated through the registry (``cslam_sim.core.plugins.plugin_field``) and aliases are
resolved in one place (:meth:`Registry.canonical`).

An alias is either a plain second name of a kind, or a *preset*: a name that also fixes some
of the kind's parameters (``@CODECS.register("pca", config=PcaParams, presets={"pca-s":
{"third": 0}})``: ``kind: pca-s`` is ``{kind: pca, third: 0}``; :meth:`Registry.preset`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

T = TypeVar("T")


class Registry(Generic[T]):
    """Maps stable ``kind`` strings (and aliases) to factories and parameter models."""

    def __init__(self, family: str) -> None:
        self.family = family
        self._items: dict[str, T] = {}
        self._aliases: dict[str, str] = {}
        self._configs: dict[str, type] = {}
        self._presets: dict[str, dict[str, Any]] = {}

    def register(self, kind: str, *aliases: str, config: type | None = None,
                 presets: dict[str, dict[str, Any]] | None = None) -> Callable[[T], T]:
        """Decorator: register ``obj`` under ``kind`` and optional aliases; ``config`` is
        the kind's pydantic parameter model (its ``kind`` field a ``Literal[kind]``);
        ``presets`` maps further alias names to the parameter values each one fixes."""
        presets = presets or {}

        def deco(obj: T) -> T:
            for name in (kind, *aliases, *presets):
                if name in self._items or name in self._aliases:
                    raise ValueError(f"{self.family}: kind {name!r} registered twice")
            self._items[kind] = obj
            for alias in (*aliases, *presets):
                self._aliases[alias] = kind
            for name, fixed in presets.items():
                self._presets[name] = dict(fixed)
            if config is not None:
                self._configs[kind] = config
            return obj

        return deco

    def unregister(self, kind: str) -> None:
        """Remove ``kind`` with its aliases and model (a plug-in registered for a while, e.g.
        by a test)."""
        canonical = self.canonical(kind)
        del self._items[canonical]
        self._configs.pop(canonical, None)
        for alias in [a for a, k in self._aliases.items() if k == canonical]:
            del self._aliases[alias]
            self._presets.pop(alias, None)

    def canonical(self, kind: str) -> str:
        """The canonical kind for ``kind`` or an alias of it (KeyError if unknown)."""
        if kind in self._items:
            return kind
        if kind in self._aliases:
            return self._aliases[kind]
        raise KeyError(f"unknown {self.family} kind {kind!r}; known: {', '.join(self.kinds())}")

    def get(self, kind: str) -> T:
        return self._items[self.canonical(kind)]

    def config(self, kind: str) -> type:
        """The parameter model registered with ``kind`` (KeyError if none)."""
        canonical = self.canonical(kind)
        if canonical not in self._configs:
            raise KeyError(f"{self.family} kind {canonical!r} has no parameter model")
        return self._configs[canonical]

    def preset(self, name: str) -> dict[str, Any]:
        """The parameter values the alias ``name`` fixes (empty for a kind or a plain alias;
        KeyError if unknown)."""
        self.canonical(name)
        return dict(self._presets.get(name, {}))

    def kinds(self) -> list[str]:
        """The kinds, sorted."""
        return sorted(self._items)

    def registered(self) -> list[str]:
        """The kinds in registration order (the order plug-in modules list them in)."""
        return list(self._items)

    def aliases(self) -> dict[str, str]:
        """Every alias (plain or preset) with the kind it names."""
        return dict(self._aliases)

    def __contains__(self, kind: object) -> bool:
        return kind in self._items or kind in self._aliases

    def __iter__(self) -> Iterator[str]:
        return iter(self.kinds())
