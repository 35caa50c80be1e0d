"""swarmsearch: cooperative search of moving targets by a swarm of fixed-wing UAVs, after
*Cooperative Search Optimization of an Unknown Dynamic Target Based on the Modified TPM*.

A thin layer over the Rust crate: every mission is flown by the crate itself.

- ``run(scenario, method=..., seed=..., set={...})``: one mission; its summary as a dict, with
  the per-step series (``steps``), ``tracks`` and events as dicts of NumPy columns.
- ``batch(scenario, methods=[...], runs=N, seed=S)``: the paired batch of the command line on
  every core, with the GIL released; returns :class:`Runs` (columns, ``to_pandas()``,
  ``to_polars()``, ``summary``).
- ``swarmsearch.env``: PettingZoo and Gymnasium environments for learning planners.

Scenarios are an embedded name (``swarmsearch.SCENARIOS``: ``"paper"``, ``"small"``, ...), a RON file's path, or a
dict of the scenario's fields (``docs/SCENARIOS.md``); ``set`` overrides fields by path
(``{"uavs.count": 8}``), as ``--set`` does. A bad scenario raises ``ValueError`` with the
command line's message.
"""

from __future__ import annotations

from typing import Optional, Sequence, Union

from . import _native
from ._args import ScenarioLike, SetLike, scenario_source, set_args
from .runs import Runs

__version__: str = _native.__version__

METHODS, PLANNERS, SCENARIOS = (tuple(x) for x in _native.names())
"""The priors, the built-in planners and the embedded scenarios."""

MOVES: tuple[tuple[int, int], ...] = tuple(tuple(m) for m in _native.moves())
"""The eight neighbour moves (dx, dy) in action order: action ``a`` moves by ``MOVES[a]``."""


def world_seed(base_seed: int, index: int) -> int:
    """The seed of world ``index`` of a batch with base seed ``base_seed`` (``runs.csv``'s
    ``world_seed``)."""
    return _native.world_seed(base_seed, index)


def run(
    scenario: ScenarioLike = "paper",
    method: Optional[str] = None,
    seed: Optional[int] = None,
    set: SetLike = None,
    planner: Optional[str] = None,
) -> dict:
    """Fly one mission, as ``swarmsearch run SCENARIO --method M --seed S --set ...`` does.

    ``method`` is a prior (``mtpm``, ``tpm``, ``mtpm_axis``, ``uniform``) or ``prior+planner``
    (``uniform+lawnmower``); ``planner`` the planner of a bare prior (default: the
    scenario's); ``seed`` the world seed (default: the scenario's).

    Returns the summary (the fields of ``summary.json``: ``captured``, ``coverage``, ``steps``,
    ...) plus ``series`` (the columns of ``steps.csv``: ``k, coverage, tpm_search_rate,
    captured, min_obstacle_distance, min_uav_distance, flying``), ``tracks`` (``k, uav, x, y,
    mode``) and ``events`` (``captures``, ``landings``, ``lost``: ``k, uav, target, x, y``),
    each a dict of NumPy columns.
    """
    path, text = scenario_source(scenario)
    return _columns(_native.run(path, text, set_args(set), method, planner, seed))


def _columns(out: dict) -> dict:
    import numpy as np

    out["tracks"]["mode"] = np.array(out["tracks"]["mode"], dtype=str)
    return out


def batch(
    scenario: ScenarioLike = "paper",
    methods: Sequence[str] = ("mtpm", "tpm"),
    runs: int = 30,
    seed: Union[int, Sequence[int], None] = None,
    set: SetLike = None,
    planner: Optional[str] = None,
    baseline: Optional[str] = None,
    jobs: Optional[int] = None,
) -> Runs:
    """Fly ``runs`` paired worlds for every method, as ``swarmsearch batch`` does (world ``i``
    has seed ``world_seed(seed, i)``, every method flies the same worlds), on ``jobs`` threads
    (default: every core) with the GIL released. ``baseline`` (default ``tpm`` when it is
    among the methods, else the first) is what ``Runs.summary["comparisons"]`` compares with.
    ``seed`` may be a list of base seeds, pooled as ``swarmsearch batch --seed 11,4242`` pools
    them: ``runs`` worlds each, world ``i`` being world ``i % runs`` of ``seed[i // runs]``.
    """
    if isinstance(methods, str):
        methods = [m for m in methods.split(",") if m]
    path, text = scenario_source(scenario)
    seeds = None if seed is None else [seed] if isinstance(seed, int) else list(seed)
    rows, wall, summary = _native.batch(
        path, text, set_args(set), list(methods), runs, seeds, planner, baseline, jobs
    )
    return Runs(rows, wall, summary)


__all__ = ["run", "batch", "Runs", "world_seed", "METHODS", "PLANNERS", "SCENARIOS", "MOVES"]
