"""How Python arguments reach the Rust crate: a scenario by name, path or dict, and overrides."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Sequence, Union

ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]
SetLike = Union[None, Mapping[str, Any], Sequence[str]]


def scenario_source(scenario: ScenarioLike) -> tuple[str | None, str | None]:
    """(path or embedded name, JSON text) for the native side: exactly one is given."""
    if isinstance(scenario, Mapping):
        return None, json.dumps(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        return os.fspath(scenario), None
    raise TypeError(
        f"scenario: expected an embedded scenario's name ('paper', 'small', ...), a path or a dict, "
        f"not {type(scenario).__name__}"
    )


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (tuple, list, dict)):
        return json.dumps(v)
    raise TypeError(f"set: cannot pass a {type(v).__name__} ({v!r}) as a scenario value")


def set_args(sets: SetLike) -> list[str]:
    """`{"uavs.count": 8}` or `["uavs.count=8"]` as the command line's PATH=VALUE strings."""
    if sets is None:
        return []
    if isinstance(sets, Mapping):
        return [f"{k}={_value(v)}" for k, v in sets.items()]
    if isinstance(sets, str):
        return [sets]
    out = []
    for s in sets:
        if not isinstance(s, str):
            raise TypeError(f"set: expected 'PATH=VALUE' strings or a dict, found {s!r}")
        out.append(s)
    return out


_U64 = 2**64


def integer(name: str, v: Any, minimum: int = 0, maximum: int = _U64 - 1) -> int:
    """`v` as an int in [minimum, maximum], or a ValueError (TypeError for a non-integer) that
    names the argument: a negative seed is a clear error, not an OverflowError from the native
    side."""
    import numpy as np

    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, not {type(v).__name__} ({v!r})")
    v = int(v)
    if v < minimum:
        lowest = "0 or more" if minimum == 0 else f"at least {minimum}"
        raise ValueError(f"{name}: {v}; give {lowest}")
    if v > maximum:
        raise ValueError(f"{name}: {v} is too large (at most {maximum})")
    return v


def optional_integer(name: str, v: Any, minimum: int = 0, maximum: int = _U64 - 1):
    """:func:`integer`, passing ``None`` through."""
    return None if v is None else integer(name, v, minimum, maximum)
