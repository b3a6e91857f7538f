"""Identity of a run: one hash of the fully resolved scenario (seed included).

``run.json`` records it as ``scenario_hash`` and a sweep uses it as ``run_id``, so the same
resolved scenario always has the same identity on any process or machine, and any change to
a resolved value (an edited sweep file, a new default) gives a new one.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

HASH_HEX_CHARS = 16
"""Length of the identity string (64 bits of SHA-256: collisions are not a concern)."""


def scenario_hash(resolved: Any) -> str:
    """Hex identity of a resolved scenario: a ``Scenario`` or its ``model_dump(mode="json")``.

    The scenario is serialised as canonical JSON (sorted keys, no whitespace), so the hash
    depends only on the values, never on key order or the process that computes it."""
    data = resolved.model_dump(mode="json") if hasattr(resolved, "model_dump") else resolved
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:HASH_HEX_CHARS]


NUMERIC_PACKAGES = ("numpy", "scipy", "gtsam", "opencv-python-headless", "scikit-learn",
                    "pandas", "simpy", "pykdtree", "numba", "pydantic")
"""Installed packages whose versions can change a run's numbers in the last digits."""


def environment() -> dict[str, Any]:
    """Python and the numeric packages' versions of this process (None: not installed).

    The same scenario and seed give the same numbers bit for bit *in one environment*; a
    different numpy or scipy may change the last digits, so run folders and sweeps record
    what made them."""
    import platform
    from importlib import metadata

    versions: dict[str, Any] = {}
    for name in NUMERIC_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"python": platform.python_version(), "machine": platform.machine(), **versions}
