"""Named layouts of the flat observation and global state vectors.

A layout is defined once per config and exported, so that users and
policies read fields by name instead of by magic offsets::

    spec = env.observation_spec
    obs = observations["auv_0"]
    rel_point = obs[spec["capture_point"]]      # or spec.unflatten(obs)["capture_point"]
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

__all__ = ["Field", "VectorLayout"]


@dataclass(frozen=True)
class Field:
    """One named slice of a flat vector.

    Attributes:
        name: Field name.
        size: Number of entries.
        low: Lower bound of every entry.
        high: Upper bound of every entry.
        description: What the entries mean and how they are normalized.
    """

    name: str
    size: int
    low: float
    high: float
    description: str


class VectorLayout:
    """An ordered set of named fields laid end to end in a float32 vector.

    Args:
        fields: The fields, in order.
    """

    def __init__(self, fields: list[Field]) -> None:
        self.fields: tuple[Field, ...] = tuple(fields)
        self.slices: dict[str, slice] = {}
        start = 0
        for f in self.fields:
            if f.name in self.slices:
                raise ValueError(f"duplicate field {f.name!r}")
            self.slices[f.name] = slice(start, start + f.size)
            start += f.size
        self.size = start
        self.low = np.concatenate(
            [np.full(f.size, f.low, np.float32) for f in self.fields] or [np.zeros(0, np.float32)]
        )
        self.high = np.concatenate(
            [np.full(f.size, f.high, np.float32) for f in self.fields] or [np.zeros(0, np.float32)]
        )

    def __getitem__(self, name: str) -> slice:
        """The slice of field ``name``."""
        try:
            return self.slices[name]
        except KeyError:
            raise KeyError(f"no field {name!r}; fields: {list(self.slices)}") from None

    def __iter__(self) -> Iterator[Field]:
        return iter(self.fields)

    def __len__(self) -> int:
        return self.size

    def unflatten(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """Split a vector (or a batch, fields on the last axis) into named views."""
        return {name: vector[..., s] for name, s in self.slices.items()}

    def describe(self) -> str:
        """A Markdown table of the layout (used in the env's documentation)."""
        rows = ["| Index | Field | Size | Range | Meaning |", "|---|---|---|---|---|"]
        for f in self.fields:
            s = self.slices[f.name]
            rows.append(f"| {s.start}:{s.stop} | {f.name} | {f.size} | [{f.low:g}, {f.high:g}] | {f.description} |")
        return "\n".join(rows)
