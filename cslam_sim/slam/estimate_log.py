"""``EstimateLog``: the rows of ``estimates.csv``, kept as columns.

The server logs the anchors each optimisation moved. On a long mission that is millions of
rows (the fleet's 24-hour run: 2.3 M), and as one dict each they held about 1 GB by the
mission's end; here a row is 40 bytes (time, pose, the anchor's number in a table of
anchors). It reads as the sequence of row dicts it stands for (``log[i]``, iteration), so
the writer and any caller see the same rows, in the same order, with the same values.
"""

from __future__ import annotations

from array import array
from collections.abc import Iterator, Sequence

ProductKey = tuple[str, str, int]


class EstimateLog(Sequence):
    """Rows ``{"t_s", "vehicle", "product", "index", "x_m", "y_m", "yaw_rad"}``, appended
    with :meth:`append` and read back as dicts."""

    def __init__(self) -> None:
        self._t = array("d")
        self._x = array("d")
        self._y = array("d")
        self._yaw = array("d")
        self._anchor = array("l")
        self._keys: list[ProductKey] = []
        self._number: dict[ProductKey, int] = {}

    def append(self, t_s: float, key: ProductKey, x_m: float, y_m: float, yaw_rad: float) -> None:
        number = self._number.get(key)
        if number is None:
            number = self._number[key] = len(self._keys)
            self._keys.append(key)
        self._t.append(t_s)
        self._anchor.append(number)
        self._x.append(x_m)
        self._y.append(y_m)
        self._yaw.append(yaw_rad)

    def __len__(self) -> int:
        return len(self._t)

    def _row(self, i: int) -> dict:
        vehicle, product, index = self._keys[self._anchor[i]]
        return {"t_s": self._t[i], "vehicle": vehicle, "product": product, "index": index,
                "x_m": self._x[i], "y_m": self._y[i], "yaw_rad": self._yaw[i]}

    def __getitem__(self, i):  # noqa: ANN001, ANN204 - an index or a slice, as a list's
        if isinstance(i, slice):
            return [self._row(k) for k in range(*i.indices(len(self)))]
        n = len(self)
        if not -n <= i < n:
            raise IndexError("estimate row index out of range")
        return self._row(i % n)

    def __iter__(self) -> Iterator[dict]:
        for i in range(len(self)):
            yield self._row(i)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EstimateLog | list):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other, strict=True))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment] - mutable, like a list
