"""`Runs`: a batch's rows as columns, like the command line's `runs.csv`."""

from __future__ import annotations

from typing import Any, Iterator, Mapping

import numpy as np


class Runs(Mapping[str, np.ndarray]):
    """The runs of a batch, one row per (world, method) in that order, as NumPy columns.

    ``runs["captured"]`` is a column; ``runs.columns`` their names (those of ``runs.csv``,
    plus ``wall_ms``; ``capture_steps`` holds one integer array per run, the steps of its
    captures in increasing order); ``runs.summary`` the batch's statistics (the command line's
    ``summary.json``: ``methods.<m>.<metric>`` and ``comparisons.<m>.<metric>`` against the
    baseline). ``to_pandas()`` and ``to_polars()`` build a data frame when those libraries are
    installed (neither is a dependency).
    """

    def __init__(self, rows: list[dict[str, Any]], wall_ms: list[float], summary: dict):
        self.summary: dict = summary
        names = list(rows[0].keys()) if rows else []
        cols: dict[str, np.ndarray] = {}
        for name in names:
            values = [r[name] for r in rows]
            if name == "method":
                cols[name] = np.array(values, dtype=object)
            elif name == "capture_steps":
                # runs.csv's "35 120 455": one int64 array per run (empty when none captured).
                col = np.empty(len(values), dtype=object)
                for i, v in enumerate(values):
                    col[i] = np.array([int(t) for t in v.split()], dtype=np.int64)
                cols[name] = col
            elif name == "last_capture_step":
                cols[name] = np.array([np.nan if v is None else v for v in values], dtype=float)
            elif all(isinstance(v, bool) for v in values):
                cols[name] = np.array(values, dtype=bool)
            elif all(isinstance(v, int) and not isinstance(v, bool) for v in values):
                cols[name] = np.array(values, dtype=np.uint64 if name == "world_seed" else np.int64)
            else:
                cols[name] = np.array(
                    [np.inf if v is None else v for v in values], dtype=float
                )
        cols["wall_ms"] = np.array(wall_ms, dtype=float)
        self._cols = cols

    @property
    def columns(self) -> list[str]:
        return list(self._cols)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._cols[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._cols)

    def __len__(self) -> int:
        return len(self._cols)

    @property
    def rows(self) -> int:
        """Number of runs."""
        return len(self._cols["wall_ms"])

    def method(self, name: str) -> dict[str, np.ndarray]:
        """The columns of one method's runs (in world order)."""
        keep = self._cols["method"] == name
        if not keep.any():
            have = sorted(set(self._cols["method"]))
            raise KeyError(f"method {name!r}: the batch ran {', '.join(have)}")
        return {k: v[keep] for k, v in self._cols.items()}

    def to_pandas(self):
        """A pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame({k: list(v) if v.dtype == object else v for k, v in self._cols.items()})

    def to_polars(self):
        """A polars DataFrame (needs polars)."""
        try:
            import polars as pl
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_polars() needs polars: pip install polars") from e
        return pl.DataFrame({k: list(v) if v.dtype == object else v for k, v in self._cols.items()})

    def __repr__(self) -> str:
        methods = sorted(set(self._cols.get("method", [])))
        return f"Runs({self.rows} runs of {', '.join(methods)}; columns: {', '.join(self.columns)})"
