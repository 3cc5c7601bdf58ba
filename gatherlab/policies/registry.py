"""One registry shape for every kind of policy: a table by name and its decorator."""
from __future__ import annotations

from typing import Callable


def registrar(table: dict[str, type], what: str) -> Callable[[str], Callable[[type], type]]:
    """A class decorator factory that registers classes in ``table`` by name
    (``what`` names the kind in the error for a name registered twice)."""

    def register(name: str) -> Callable[[type], type]:
        def deco(cls: type) -> type:
            if name in table:
                raise ValueError(f"{what} {name!r} registered twice")
            cls.name = name  # type: ignore[attr-defined]
            table[name] = cls
            return cls

        return deco

    return register
