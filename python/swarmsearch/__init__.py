"""swarmsearch: cooperative search of moving targets by a swarm of fixed-wing UAVs, after
*Cooperative Search Optimization of an Unknown Dynamic Target Based on the Modified TPM*.

A thin layer over the Rust crate: every mission is flown by the crate itself.

- ``run(scenario, method=..., seed=..., set={...})``: one mission; its summary as a dict, with
  the per-step series (``steps``), ``tracks`` and events as dicts of NumPy columns.
- ``batch(scenario, methods=[...], runs=N, seed=S)``: the paired batch of the command line on
  every core, with the GIL released; returns :class:`Runs` (columns, ``to_pandas()``,
  ``to_polars()``, ``summary``).
- ``evaluate(policy, scenario, runs=30, seeds=[...], against=[...])``: a planner written in
  Python flown on the batch's worlds and compared with the built-in ones as ``batch`` compares
  them (``bench(policy)``: on the benchmark suite).
- ``swarmsearch.env``: PettingZoo and Gymnasium environments for learning planners (the
  Gymnasium id ``swarmsearch/SwarmSearch-v0``, for ``gymnasium.make`` and ``make_vec``).

Scenarios are an embedded name (``swarmsearch.SCENARIOS``: ``"paper"``, ``"small"``, ...), a RON file's path, or a
dict of the scenario's fields (``docs/SCENARIOS.md``); ``set`` overrides fields by path
(``{"uavs.count": 8}``), as ``--set`` does. A bad scenario raises ``ValueError`` with the
command line's message.
"""

from __future__ import annotations

from typing import Optional, Sequence, Union

import numpy as np

from . import _native
from ._args import ScenarioLike, SetLike, integer, optional_integer, scenario_source, set_args
from .runs import Runs

__version__: str = _native.__version__

METHODS, PLANNERS, SCENARIOS = (tuple(x) for x in _native.names())
"""The priors (``method``: ``mtpm``, ``tpm``, ``mtpm_axis``, ``uniform``), the planners
(``planner``: the built-in ones, then ``external``, a planner the host brings: the envs' policy;
``run`` and ``batch`` fly the built-in ones only) and the embedded scenarios."""

MOVES: tuple[tuple[int, int], ...] = tuple(tuple(m) for m in _native.moves())
"""The eight neighbour moves (dx, dy) in action order: action ``a`` moves by ``MOVES[a]``."""


def world_seed(base_seed: int, index: int) -> int:
    """The seed of world ``index`` of a batch with base seed ``base_seed`` (``runs.csv``'s
    ``world_seed``)."""
    return _native.world_seed(integer("base_seed", base_seed), integer("index", index))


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
    seed = optional_integer("seed", seed)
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
    (default: every core) with the GIL released; Ctrl-C (``KeyboardInterrupt``) stops it
    once the missions under way have finished. ``baseline`` (default ``tpm`` when it is
    among the methods, else the last, as ``swarmsearch batch`` chooses) is what ``Runs.summary["comparisons"]`` compares with.
    ``seed`` may be a list of base seeds, pooled as ``swarmsearch batch --seed 11,4242`` pools
    them: ``runs`` worlds each, world ``i`` being world ``i % runs`` of ``seed[i // runs]``.
    """
    if isinstance(methods, str):
        methods = [m for m in methods.split(",") if m]
    path, text = scenario_source(scenario)
    if seed is None:
        seeds = None
    elif isinstance(seed, (int, np.integer)):
        seeds = [integer("seed", seed)]
    else:
        seeds = [integer("seed", s) for s in seed]
    runs = integer("runs", runs, 1, 2**32 - 1)
    jobs = optional_integer("jobs", jobs, 1, 2**16)
    rows, wall, summary = _native.batch(
        path, text, set_args(set), list(methods), runs, seeds, planner, baseline, jobs
    )
    return Runs(rows, wall, summary)


from .evaluate import (  # noqa: E402
    BENCH_METHODS,
    BENCH_SCENARIOS,
    REPORT_SEEDS,
    RUNS_PER_SEED,
    Evaluation,
    Suite,
    bench,
    evaluate,
)


def _register() -> None:
    """The Gymnasium id ``swarmsearch/SwarmSearch-v0`` (``gymnasium.make`` and
    ``gymnasium.make_vec``; the env module is imported only when one is made)."""
    from gymnasium.envs.registration import register, registry

    if "swarmsearch/SwarmSearch-v0" not in registry:
        register(
            id="swarmsearch/SwarmSearch-v0",
            entry_point="swarmsearch.env:SwarmSearchEnv",
            vector_entry_point="swarmsearch.env:SwarmSearchVectorEnv",
        )


_register()

__all__ = [
    "run",
    "batch",
    "evaluate",
    "bench",
    "Evaluation",
    "Suite",
    "Runs",
    "world_seed",
    "METHODS",
    "PLANNERS",
    "SCENARIOS",
    "MOVES",
    "BENCH_SCENARIOS",
    "BENCH_METHODS",
    "REPORT_SEEDS",
    "RUNS_PER_SEED",
]
