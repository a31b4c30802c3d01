"""One place per component for Python-side parameters: dataclass fields with unit and range.

    @dataclass(frozen=True)
    class LidarParams(Params):
        rings: int = param(16, "", 1, 128, "laser rings")

``Params.__post_init__`` validates every field against its declared range (and type), and
``from_dict`` rejects unknown keys, so a misspelt key is an error instead of a silent default.
``fields_table`` gives the rows of the generated parameter reference (``docs/parameters.md``).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Self


def param(default: Any, unit: str, low: float | None, high: float | None, doc: str) -> Any:
    """A dataclass field with its unit [`unit`], inclusive range [low, high] and a description.

    `low`/`high` of None mean unbounded; non-numeric fields (str, tuple) take None for both.
    """
    return dataclasses.field(
        default=default, metadata={"unit": unit, "low": low, "high": high, "doc": doc}
    )


class Params:
    """Mix-in for frozen dataclasses whose fields were declared with `param`."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            low, high = f.metadata.get("low"), f.metadata.get("high")
            if low is None and high is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise TypeError(f"{type(self).__name__}.{f.name} must be a number, got {value!r}")
            if isinstance(f.default, int) and not isinstance(value, int):
                raise TypeError(f"{type(self).__name__}.{f.name} must be an integer, got {value!r}")
            if (
                not math.isfinite(value)
                or (low is not None and value < low)
                or (high is not None and value > high)
            ):
                unit = f" {f.metadata['unit']}" if f.metadata["unit"] else ""
                raise ValueError(
                    f"{type(self).__name__}.{f.name} = {value!r}{unit} is outside [{low}, {high}]"
                )

    @classmethod
    def from_dict(cls, values: dict[str, Any] | None = None) -> Self:
        """An instance from a dict of overrides; unknown keys raise KeyError naming them."""
        values = dict(values or {})
        names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(values) - names)
        if unknown:
            raise KeyError(f"unknown {cls.__name__} keys {unknown}; known: {sorted(names)}")
        return cls(**values)

    def replace(self, **changes: Any) -> Self:
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    @classmethod
    def fields_table(cls) -> list[dict[str, Any]]:
        """name, default, unit, low, high, doc of every field, in declaration order."""
        return [
            {"name": f.name, "default": f.default, **f.metadata}
            for f in dataclasses.fields(cls)  # type: ignore[arg-type]
        ]
