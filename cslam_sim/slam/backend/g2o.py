"""``graph.g2o``: the server's final pose graph in g2o's text format (docs/backend.md,
"graph.g2o").

Lines (g2o's 2-D types; information matrices are the upper triangle, row by row):

- ``VERTEX_SE2 id x y theta`` — every ``Pose2`` node at its latest estimate;
- ``VERTEX_XY id x y`` — every landmark;
- ``EDGE_SE2 i j dx dy dtheta I11 I12 I13 I22 I23 I33`` — odometry, known-inlier betweens
  and the *accepted* robust edges (loop closures with weight ≥ 0.5 at the last solve, or
  added after it); ``(dx, dy, dtheta) = between(i, j)``, information ``Σ⁻¹`` in the
  ``(x, y, θ)`` body frame of ``i`` — the pose graph's own convention, and g2o's;
- ``EDGE_SE2_XY i j x y I11 I12 I22`` — landmark observations (known inliers and accepted
  robust ones): the landmark at ``(x, y)`` in the body frame of pose ``i``;
- a trailing block of ``#`` comment lines: the id scheme, the vehicles, the priors
  (``# PRIOR_SE2 id x y theta I…`` / ``# PRIOR_XY id x y I…``: g2o has no prior edge) and
  the rejected robust edges. It comes last because ``gtsam.readG2o`` (4.3) stops reading
  edges at the first line it cannot parse: a header would hide every edge after it.

Vertex ids (all below 2³¹, the range of g2o's ``int`` ids):

=============================  ==================================================
anchor ``n`` of vehicle ``k``   ``k·1 000 000 + n``
generic node ``n`` of family g  ``100 000 000 + g·1 000 000 + n``
scan-line ``n`` of vehicle k    ``1 000 000 000 + k·10 000 000 + n``
landmark ``j``                  ``2 000 000 000 + j``
=============================  ==================================================

``k`` is the vehicle's registration order (:meth:`PoseGraph.vehicles`), ``g`` the order in
which generic key chars first appear. ``gtsam.readG2o(path, is3D=False)`` reads the
``VERTEX_SE2`` / ``EDGE_SE2`` lines as ``Pose2`` values keyed by the id and
``BetweenFactorPose2`` factors, and ``VERTEX_XY`` as a ``Point2`` keyed
``gtsam.symbol('l', id)``; it skips ``EDGE_SE2_XY`` (g2o itself reads it), so
:func:`read_g2o` here reads every line back. Numbers are Python's shortest round-trip
``repr``: lossless and identical for identical graphs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend import NodeLabel, PoseGraph

ANCHOR_STRIDE = 1_000_000
GENERIC_BASE = 100_000_000
SCANLINE_BASE = 1_000_000_000
SCANLINE_STRIDE = 10_000_000
LANDMARK_BASE = 2_000_000_000
MAX_FAMILIES = 100
MAX_LANDMARKS = 100_000_000


def g2o_vertex_ids(graph: PoseGraph) -> dict[NodeLabel | int, int]:
    """The g2o id of every node: pose labels and landmark indices (table above)."""
    vehicle_index = {name: k for k, name in enumerate(graph.vehicles())}
    generic_index = _generic_families(graph)
    ids: dict[NodeLabel | int, int] = {}
    for label in graph.nodes():
        kind, index = graph.node_kind(label), int(label[1])
        if kind == "generic":
            ids[label] = _id(GENERIC_BASE, generic_index[label[0]], ANCHOR_STRIDE, index, label)
        else:
            vehicle = graph.node_vehicle(label)
            assert vehicle is not None
            if kind == "anchor":
                ids[label] = _id(0, vehicle_index[vehicle], ANCHOR_STRIDE, index, label)
            else:
                ids[label] = _id(
                    SCANLINE_BASE, vehicle_index[vehicle], SCANLINE_STRIDE, index, label
                )
    for j in graph.landmark_ids():
        if not 0 <= j < MAX_LANDMARKS:
            raise ConfigError("graph.g2o", f"landmark index {j} outside 0..{MAX_LANDMARKS - 1}")
        ids[j] = LANDMARK_BASE + j
    return ids


def write_g2o(graph: PoseGraph, path: str | Path, notes: list[str] | None = None) -> Path:
    """Write ``graph`` (latest estimates, odometry, accepted robust edges and landmark
    observations) to ``path``; ``notes`` become extra trailing comment lines (e.g. how
    node indices map to submaps). Returns the path."""
    path = Path(path)
    ids = g2o_vertex_ids(graph)
    lines: list[str] = []
    for label, pose in graph.poses().items():
        lines.append(_join("VERTEX_SE2", ids[label], *pose))
    for j, xy in graph.landmarks().items():
        lines.append(_join("VERTEX_XY", ids[j], *xy))
    rejected: list[str] = []
    for edge in graph.between_edges():
        row = _join("EDGE_SE2", ids[edge.node_a], ids[edge.node_b], *edge.delta, *_upper(edge.cov))
        weight = graph.lc_weight(edge.lc_id) if edge.lc_id is not None else None
        if weight is not None and weight < 0.5:
            rejected.append(f"# REJECTED weight {float(weight)!r} {row}")
        else:
            lines.append(row)
    for obs in graph.observations():
        row = _join("EDGE_SE2_XY", ids[obs.node], ids[obs.landmark], *obs.xy, *_upper(obs.cov))
        weight = graph.obs_weight(obs.obs_id) if obs.robust else None
        if weight is not None and weight < 0.5:
            rejected.append(f"# REJECTED weight {float(weight)!r} {row}")
        else:
            lines.append(row)
    lines += _trailer(graph, ids) + rejected + [f"# {note}" for note in (notes or [])]
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass
class G2oGraph:
    """Everything :func:`write_g2o` writes, read back by :func:`read_g2o`."""

    vertices_se2: dict[int, np.ndarray] = field(default_factory=dict)
    vertices_xy: dict[int, np.ndarray] = field(default_factory=dict)
    edges_se2: list[tuple[int, int, np.ndarray, np.ndarray]] = field(default_factory=list)
    """``(i, j, [dx, dy, dtheta], 3×3 information)``."""
    edges_se2_xy: list[tuple[int, int, np.ndarray, np.ndarray]] = field(default_factory=list)
    """``(i, j, [x, y], 2×2 information)``."""
    priors: list[tuple[int, np.ndarray, np.ndarray]] = field(default_factory=list)
    """``(id, value, information)`` from the ``# PRIOR_SE2`` / ``# PRIOR_XY`` comments."""
    comments: list[str] = field(default_factory=list)


def read_g2o(path: str | Path) -> G2oGraph:
    """Read a g2o file of the types above (unknown tags are kept as comments)."""
    out = G2oGraph()
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        tokens = line.split()
        if not tokens:
            continue
        if tokens[0] == "#":
            out.comments.append(line)
            if len(tokens) > 1 and tokens[1] in ("PRIOR_SE2", "PRIOR_XY"):
                dim = 3 if tokens[1] == "PRIOR_SE2" else 2
                vals = _floats(tokens[3:], dim + dim * (dim + 1) // 2, path, number)
                out.priors.append((int(tokens[2]), vals[:dim], _full(vals[dim:], dim)))
            continue
        tag = tokens[0]
        if tag == "VERTEX_SE2":
            out.vertices_se2[int(tokens[1])] = _floats(tokens[2:], 3, path, number)
        elif tag == "VERTEX_XY":
            out.vertices_xy[int(tokens[1])] = _floats(tokens[2:], 2, path, number)
        elif tag in ("EDGE_SE2", "EDGE_SE2_XY"):
            dim = 3 if tag == "EDGE_SE2" else 2
            vals = _floats(tokens[3:], dim + dim * (dim + 1) // 2, path, number)
            edge = (int(tokens[1]), int(tokens[2]), vals[:dim], _full(vals[dim:], dim))
            (out.edges_se2 if dim == 3 else out.edges_se2_xy).append(edge)
        else:
            out.comments.append(line)
    return out


# ---------------------------------------------------------------------- internals
def _id(base: int, family: int, stride: int, index: int, label: object) -> int:
    if not 0 <= family < MAX_FAMILIES:
        raise ConfigError("graph.g2o", f"{label}: more than {MAX_FAMILIES} key families")
    if not 0 <= index < stride:
        raise ConfigError("graph.g2o", f"{label}: node index outside 0..{stride - 1}")
    return base + family * stride + index


def _generic_families(graph: PoseGraph) -> dict[str, int]:
    """Generic key char -> family index, in order of first appearance."""
    families: dict[str, int] = {}
    for label in graph.nodes():
        if graph.node_kind(label) == "generic":
            families.setdefault(label[0], len(families))
    return families


def _upper(cov: np.ndarray) -> list[float]:
    """Upper triangle, row by row, of the information ``cov⁻¹``."""
    cov = np.asarray(cov, dtype=float)
    info = np.linalg.inv(0.5 * (cov + cov.T))
    info = 0.5 * (info + info.T)
    rows, cols = np.triu_indices(cov.shape[0])
    return [float(v) for v in info[rows, cols]]


def _full(upper: np.ndarray, dim: int) -> np.ndarray:
    mat = np.zeros((dim, dim))
    rows, cols = np.triu_indices(dim)
    mat[rows, cols] = upper
    mat[cols, rows] = upper
    return mat


def _join(tag: str, *items: object) -> str:
    return " ".join([tag] + [str(v) if isinstance(v, int) else repr(float(v)) for v in items])  # type: ignore[arg-type]


def _floats(tokens: list[str], n: int, path: str | Path, number: int) -> np.ndarray:
    if len(tokens) < n:
        raise ConfigError(str(path), f"line {number}: expected {n} numbers, got {len(tokens)}")
    try:
        return np.array([float(t) for t in tokens[:n]])
    except ValueError as exc:
        raise ConfigError(str(path), f"line {number}: {exc}") from None


def _trailer(graph: PoseGraph, ids: dict[NodeLabel | int, int]) -> list[str]:
    lines = [
        "# cslam_sim pose graph (docs/backend.md, graph.g2o). Vertex ids:",
        f"#   anchor n of vehicle k: k*{ANCHOR_STRIDE} + n",
        f"#   generic node n of family g: {GENERIC_BASE} + g*{ANCHOR_STRIDE} + n",
        f"#   scan-line n of vehicle k: {SCANLINE_BASE} + k*{SCANLINE_STRIDE} + n",
        f"#   landmark j: {LANDMARK_BASE} + j",
    ]
    for k, (name, (char, _, _)) in enumerate(graph.vehicles().items()):
        lines.append(f"# VEHICLE {k} {name} key_char {char}")
    for char, g in _generic_families(graph).items():
        lines.append(f"# GENERIC {g} key_char {char}")
    for prior in graph.priors():
        tag = "PRIOR_XY" if isinstance(prior.node, int) else "PRIOR_SE2"
        lines.append("# " + _join(tag, ids[prior.node], *prior.value, *_upper(prior.cov)))
    return lines
