"""``evaluate`` and ``bench``: a planner written in Python on the command line's paired worlds,
with the command line's statistics (``swarmsearch batch``'s ``summary.json``, computed by the
same Rust code)."""

from __future__ import annotations

import time
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from . import _native
from ._args import ScenarioLike, SetLike, integer, scenario_source, set_args
from .runs import Runs

Policy = Callable[[dict, Any], dict]

BENCH_SCENARIOS, BENCH_METHODS, REPORT_SEEDS, RUNS_PER_SEED = (
    lambda s: (tuple(s[0]), tuple(s[1]), tuple(s[2]), s[3])
)(_native.bench_suite())


def _frame(rows: list[dict]):
    """The rows as a pandas DataFrame when pandas is installed, else the list of dicts."""
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


class Evaluation:
    """What :func:`evaluate` returns.

    - ``name``: the policy's label (its rows' ``method``);
    - ``runs``: every run, one row per (world, method) with ``runs.csv``'s fields and
      ``wall_ms``: a pandas ``DataFrame`` when pandas is installed, else a list of dicts;
    - ``columns``: the same runs as :class:`swarmsearch.Runs` (NumPy columns);
    - ``summary``: the batch summary of every method, as ``swarmsearch batch`` writes
      ``summary.json``, its comparisons against ``baseline``;
    - ``comparisons``: ``comparisons[b][metric]``, the policy against each built-in method ``b``
      on the same worlds (policy minus ``b``: ``mean_diff``, its 95% interval ``ci95``, the
      Wilcoxon ``p_value``, ``wins_ties_losses``, ...);
    - ``table(metric)``: the methods ranked by a metric's mean, as text.
    """

    def __init__(self, name, rows, wall, summary, comparisons, methods):
        self.name: str = name
        self._rows = [dict(r, wall_ms=w) for r, w in zip(rows, wall)]
        self.columns = Runs(rows, wall, summary)
        self.runs = _frame(self._rows)
        self.summary: dict = summary
        self.comparisons: dict = comparisons
        self.methods: list[str] = methods

    def table(self, metric: str = "captured") -> str:
        """The methods ranked by the mean of ``metric`` (best first; fewest for ``steps``,
        ``lost`` and the safety counts), with the policy's paired difference against each."""
        lower = metric in ("steps", "lost", "incursions", "separation_violations",
                           "last_capture_step")
        means = {m: self.summary["methods"][m][metric]["mean"] for m in self.methods}
        order = sorted(self.methods, key=lambda m: means[m], reverse=not lower)
        lines = [f"{metric}: mean over {self.summary['runs']} worlds",
                 f"{'rank':>4}  {'method':<24} {'mean':>9}   {self.name} minus it (95% CI), Wilcoxon p"]
        for i, m in enumerate(order, 1):
            c = self.comparisons.get(m, {}).get(metric)
            diff = "" if c is None else (
                f"{c['mean_diff']:+.3f} ({c['ci95'][0]:+.3f}, {c['ci95'][1]:+.3f}), "
                f"p = {c['p_value']:.3g}"
            )
            lines.append(f"{i:>4}  {m:<24} {means[m]:>9.3f}   {diff}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"Evaluation({self.name!r} against {', '.join(self.methods[1:])}; {len(self._rows)} runs)"


def _name(policy, name: Optional[str]) -> str:
    if name is None:
        name = getattr(policy, "__name__", None) or type(policy).__name__
    if not isinstance(name, str) or not name or any(c in name for c in ",\n"):
        raise ValueError(f"name: {name!r}; give a non-empty label without commas")
    return name


def fly(policy: Policy, env, world_seed: Optional[int] = None, base: Optional[int] = None,
        index: Optional[int] = None) -> None:
    """Fly one episode of ``env`` (a :class:`swarmsearch.env.SwarmSearchParallelEnv`) with
    ``policy(obs, env) -> {agent: action}``: on world ``index`` of the batch with base seed
    ``base``."""
    obs, _ = env.reset(seed=base, options={"world": index})
    if hasattr(policy, "reset"):
        policy.reset(env)
    while env.agents:
        obs, *_ = env.step(policy({a: obs[a] for a in env.agents}, env))


def evaluate(
    policy: Policy,
    scenario: ScenarioLike = "paper",
    runs: int = 30,
    seeds: Union[int, Sequence[int], None] = None,
    against: Sequence[str] = BENCH_METHODS,
    method: Optional[str] = None,
    set: SetLike = None,
    name: Optional[str] = None,
    baseline: Optional[str] = None,
    jobs: Optional[int] = None,
    env_kwargs: Optional[dict] = None,
) -> Evaluation:
    """Fly ``policy`` on the worlds of ``swarmsearch batch SCENARIO --runs RUNS --seed SEEDS``
    and compare it with the built-in methods ``against`` flown on the same worlds.

    ``policy(obs, env)`` returns the live agents' actions (``{agent: action}``) from their
    PettingZoo observations ``obs`` (``env.agents``'s) in ``env``, a :class:`swarmsearch.env.SwarmSearchParallelEnv`
    (``env.expert_actions()``, ``env.action_masks()``, ``env.state()`` are there to use); a
    ``policy.reset(env)``, if it has one, is called at each episode's start. It flies over the
    prior ``method`` (default: the scenario's), the Returning UAVs flown home by the core.
    ``seeds``: base seeds (default: the scenario's seed), ``runs`` worlds each, world ``i``
    being world ``i % runs`` of ``seeds[i // runs]`` as the command line pools them; the
    benchmark's leaderboard uses ``REPORT_SEEDS`` with ``runs=RUNS_PER_SEED``. ``name``
    (default: the policy's ``__name__``) labels its rows. ``baseline`` (default: the first of
    ``against``) is what ``summary["comparisons"]`` compares with; ``comparisons`` has the
    policy against every method. ``jobs``: the built-in methods' threads (the policy flies on
    the calling thread). ``env_kwargs``: more arguments of the env (``obs_size``, ``view``,
    ``rewards``, ...).

    The statistics are the command line's (``summary.json``'s, computed by the same Rust code):
    paired by world, a 95% Student t interval of the mean difference clipped to the metric's
    range, and the two-sided Wilcoxon signed-rank test.
    """
    from .env import SwarmSearchParallelEnv

    label = _name(policy, name)
    runs = integer("runs", runs, 1, 2**32 - 1)
    if isinstance(against, str):
        against = [m for m in against.split(",") if m]
    if seeds is None:
        seed_list = None
    elif isinstance(seeds, (int, np.integer)):
        seed_list = [integer("seeds", seeds)]
    else:
        seed_list = [integer("seeds", s) for s in seeds]
    path, text = scenario_source(scenario)
    sets = set_args(set)
    rows, wall, _ = _native.batch(
        path, text, sets, list(against), runs, seed_list, None, None,
        None if jobs is None else integer("jobs", jobs, 1),
    )
    builtin = list(dict.fromkeys(r["method"] for r in rows))
    if label in builtin:
        raise ValueError(f"name: {label!r} is also a built-in method's; give the policy another")
    env = SwarmSearchParallelEnv(scenario, method=method, set=sets, **(env_kwargs or {}))
    bases = seed_list if seed_list is not None else [env.world_seed]
    mine, mine_wall = [], []
    for k, base in enumerate(bases):
        for i in range(runs):
            t = time.perf_counter()
            fly(policy, env, base=base, index=i)
            row, _ = env._env.run_row(k * runs + i, label)
            mine.append(row)
            mine_wall.append(1000.0 * (time.perf_counter() - t))
    env.close()
    methods = [label] + builtin
    every = mine + rows
    base_name = builtin[0] if baseline is None else baseline
    if base_name not in methods:
        raise ValueError(
            f"baseline: {base_name!r} is not among the methods ({', '.join(methods)})"
        )
    summary = _native.summarise_rows(every, methods, base_name, runs * len(bases), bases)
    comparisons = {
        b: _native.summarise_rows(every, [label, b], b, runs * len(bases), bases)["comparisons"][label]
        for b in builtin
    }
    return Evaluation(label, every, mine_wall + list(wall), summary, comparisons, methods)


class Suite(dict):
    """What :func:`bench` returns: ``{scenario: Evaluation}``, plus the suite's leaderboard of
    every method (the policy among them) computed by the crate as ``swarmsearch bench`` does:
    ``leaderboard`` (per scenario and method the mean captured share with its 95% interval and
    rank, and each scenario's top two compared, paired by world) and ``markdown``, the command
    line's table."""

    def __init__(self, evaluations: dict, leaderboard: dict, markdown: str):
        super().__init__(evaluations)
        self.leaderboard: dict = leaderboard
        self.markdown: str = markdown

    def __repr__(self) -> str:
        return f"Suite({', '.join(self)})"


def _suite_rows(scenario: str, ev: "Evaluation", runs: int, bases: list) -> list:
    """The evaluation's rows as the suite's: (scenario, base seed, row with its world index
    within that base seed's batch)."""
    out = []
    for r in ev._rows:
        w = int(r["world"])
        row = {k: v for k, v in r.items() if k != "wall_ms"}
        row["world"] = w % runs
        out.append((scenario, int(bases[w // runs]), row))
    return out


def bench(
    policy: Policy,
    scenarios: Sequence[str] = BENCH_SCENARIOS,
    seeds: Sequence[int] = REPORT_SEEDS,
    runs: int = RUNS_PER_SEED,
    against: Sequence[str] = BENCH_METHODS,
    name: Optional[str] = None,
    **kwargs,
) -> Suite:
    """:func:`evaluate` on every scenario of the benchmark suite (``swarmsearch bench``'s
    scenarios, methods, reporting seeds and worlds per seed by default), and the suite's
    leaderboard with the policy in it (:class:`Suite`). The full suite is 150 worlds on each of
    10 scenarios, flown by the policy in Python: give fewer ``scenarios``, ``seeds`` or ``runs``
    for a quick look (the leaderboard covers the suite's scenarios among them)."""
    seeds = [integer("seeds", s) for s in seeds]
    runs = integer("runs", runs, 1, 2**32 - 1)
    evaluations = {
        s: evaluate(policy, s, runs=runs, seeds=seeds, against=against, name=name, **kwargs)
        for s in scenarios
    }
    rows = [row for s, ev in evaluations.items() for row in _suite_rows(s, ev, runs, seeds)]
    board, markdown = _native.leaderboard(rows)
    return Suite(evaluations, board, markdown)
