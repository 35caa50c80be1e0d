"""Environments for learning planners, over the Rust simulator.

- :func:`parallel_env` / :class:`SwarmSearchParallelEnv`: a PettingZoo ``ParallelEnv``, one
  agent per UAV (``uav_0``, ``uav_1``, ...).
- :class:`SwarmSearchEnv`: a Gymnasium ``Env`` with centralised control (``MultiDiscrete``).
- :class:`SwarmSearchVectorEnv`: a Gymnasium ``VectorEnv`` stepping N missions in Rust
  threads in one call (the GIL released).

**The step.** Every mission step runs in two halves. At the *decision point* (after target
motion, sensing and the built-in planner's decision) the environment shows its observation;
``step(actions)`` then flies each agent's move, which the simulator's core checks against
eq. (2) of the paper (turn limit, map, R_safe from obstacle boundaries and other UAVs): a
forbidden move is replaced by the allowed move nearest in direction and counted as
overridden (``info["illegal"]``, the reward's ``illegal`` term), then movement, capture, the
mission state and metrics, and the next decision half.

**Actions.** ``Discrete(8)`` per agent: action ``a`` moves by ``swarmsearch.MOVES[a]`` (the
simulator's neighbour order). An agent's action is flown only while its UAV is *controlled*:
flying and Searching, or Returning when ``policy_returns=True`` (by default the core flies
Returning UAVs home, as in every run). Waiting UAVs (before their take-off slot) and
Returning ones under the built-in return ignore their action; their ``action_mask`` is all
zeros and ``info["controlled"]`` is False.

**Observation** of an agent: a dict

- ``map``: ``Box(float32, (6, obs_size, obs_size))``, an egocentric crop of ``view`` cells
  per side centred on the UAV (north-up: array row ``r`` is map y, column ``c`` map x,
  increasing), sampled at ``obs_size`` pixel centres. Channels: ``log_p`` (ln P of the
  target probability map, clamped to ``[log_floor, ln N_T + 1]``), ``pheromone`` (Aco,
  eqs. 8-9), ``searched`` (1 where a sensor disc has been), ``obstacle`` (1 inside an
  obstacle, 0.5 within R_safe of one, 1 off the map), ``uavs`` (1 where another flying UAV
  is), ``targets`` (1 where a detected, uncaptured target is). Off the map: log_floor, 0, 1,
  1, 0, 0.
- ``state``: ``Box(float32, (14,))``: resource e / E_uav, cos and sin of the heading,
  distance home / E_uav (the return rule's distance), the unit direction home (dx, dy),
  x / width, y / height, the mode one-hot (waiting, searching, returning, landed, lost),
  step / max_steps.
- ``action_mask``: ``Box(int8, (8,))``: 1 for the moves eq. (2) allows (the one forced move
  when none does), all 0 when the agent is not controlled.

**Reward** (weights in ``rewards``, defaults :data:`DEFAULT_REWARDS`): per agent, its own terms
plus the shared ones:

- ``capture`` (1.0): per target the agent captured;
- ``search`` (1.0, shared): per expected target of probability mass newly searched (the
  drop of sum P, the numerator of r_TPM, eq. 17);
- ``coverage`` (0.0, shared): per unit of r_cov (eq. 16) gained;
- ``step`` (0.0, shared): every step;
- ``illegal`` (-0.1): when the agent's action was forbidden and replaced;
- ``lost`` (-1.0): when the agent's UAV runs out of resource before landing.

The centralised and vectorised envs' reward is the team's: the shared terms once plus every
agent's own.

**Episodes.** An agent terminates when its UAV has landed or is lost; every remaining agent
is truncated at ``max_steps`` (the scenario's, or the ``max_steps`` argument). The mission
ends when no UAV is flying or waiting.

**Worlds and seeds.** ``reset(seed=s)`` starts the worlds of the batch with base seed ``s``:
the first episode flies world 0 of ``swarmsearch batch --seed s`` (world seed
``world_seed(s, 0)``), each later ``reset()`` without a seed the next world (1, 2, ...), so
``E`` episodes after ``reset(seed=s)`` fly exactly the ``E`` worlds of that batch, in order,
and a policy's results compare with the built-in planners' on the same worlds. ``options``:
``{"world": i}`` jumps to world ``i`` of the batch (of ``seed``, or of the current one);
``{"world_seed": w}`` flies the world with seed ``w`` (``runs.csv``'s ``world_seed``, the
``--seed`` of ``swarmsearch run``). Without any seed the first reset uses the scenario's seed as
the batch seed.

**Expert.** ``expert_actions()`` gives what the built-in planner (``planner``, default the
scenario's: the paper's ACO/APF) does at this decision point: flying its actions reproduces
``swarmsearch run`` with that planner, track for track (0 for agents not controlled).
"""

from __future__ import annotations

import functools
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import _native
from ._args import ScenarioLike, SetLike, scenario_source, set_args

CHANNELS, STATE = (tuple(x) for x in _native.layout())
"""The names of the map channels and of the own-state entries."""

DEFAULT_REWARDS: dict[str, float] = {
    "capture": 1.0,
    "search": 1.0,
    "coverage": 0.0,
    "step": 0.0,
    "illegal": -0.1,
    "lost": -1.0,
}
"""The reward's weights by default (see the module docs)."""

_STATE_LOW = np.array([0, -1, -1, 0, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0], dtype=np.float32)
_STATE_HIGH = np.array([1, 1, 1, 10, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], dtype=np.float32)


def _weights(rewards: Optional[dict]) -> tuple:
    w = dict(DEFAULT_REWARDS)
    for k, v in (rewards or {}).items():
        if k not in w:
            raise ValueError(f"rewards: unknown term {k!r}; terms: {', '.join(DEFAULT_REWARDS)}")
        w[k] = float(v)
    return tuple(w[k] for k in DEFAULT_REWARDS)


def _native_args(scenario, set, max_steps):
    path, text = scenario_source(scenario)
    sets = set_args(set)
    if max_steps is not None:
        sets.append(f"max_steps={int(max_steps)}")
    return path, text, sets


class _Worlds:
    """Which world the next reset flies (see the module docs, "Worlds and seeds")."""

    def __init__(self, base: int):
        self.base = base
        self.next = 0

    def choose(self, seed: Optional[int], options: Optional[dict]) -> tuple[str, int, int]:
        options = options or {}
        if seed is not None:
            self.base = int(seed)
            self.next = 0
        if "world_seed" in options:
            return "seed", int(options["world_seed"]), 0
        if "world" in options:
            self.next = int(options["world"])
        index = self.next
        self.next += 1
        return "batch", self.base, index


def _reset(native, worlds: _Worlds, seed, options):
    kind, a, b = worlds.choose(seed, options)
    if kind == "seed":
        native.reset(a)
    else:
        native.reset_batch(a, b)


def _map_space(native, lead: tuple[int, ...], size: int) -> spaces.Box:
    low, high = (np.asarray(x, dtype=np.float32) for x in native.bounds())
    shape = lead + (len(CHANNELS), size, size)
    low = np.broadcast_to(low[:, None, None], shape).astype(np.float32)
    high = np.broadcast_to(high[:, None, None], shape).astype(np.float32)
    return spaces.Box(low, high, dtype=np.float32)


def _obs_space(native, lead: tuple[int, ...], size: int) -> spaces.Dict:
    return spaces.Dict(
        {
            "map": _map_space(native, lead, size),
            "state": spaces.Box(
                np.broadcast_to(_STATE_LOW, lead + _STATE_LOW.shape).copy(),
                np.broadcast_to(_STATE_HIGH, lead + _STATE_HIGH.shape).copy(),
                dtype=np.float32,
            ),
            "action_mask": spaces.Box(0, 1, lead + (8,), dtype=np.int8),
        }
    )


class SwarmSearchParallelEnv(ParallelEnv):
    """The PettingZoo ``ParallelEnv``: one agent per UAV. See the module docs.

    Arguments: ``scenario`` (name, path or dict), ``method`` (the prior, or ``prior+planner``),
    ``planner`` (the expert's and the built-in planner's, default the scenario's), ``set``
    (field overrides), ``obs_size`` (pixels per side, default 21), ``view`` (cells per side of
    the crop, default 210), ``log_floor`` (default -30), ``rewards`` (weights by term),
    ``policy_returns`` (the policy flies Returning UAVs too), ``max_steps``, ``render_mode``
    (``"rgb_array"``), ``render_size`` (pixels of the longer side), ``record`` (keep series and
    tracks: ``summary()``, ``tracks_csv()``), ``seed`` (the batch seed of the first reset).
    """

    metadata = {"name": "swarmsearch_v0", "render_modes": ["rgb_array"], "is_parallelizable": True}

    def __init__(
        self,
        scenario: ScenarioLike = "paper",
        method: Optional[str] = None,
        planner: Optional[str] = None,
        set: SetLike = None,
        obs_size: int = 21,
        view: float = 210.0,
        log_floor: float = -30.0,
        rewards: Optional[dict] = None,
        policy_returns: bool = False,
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        render_size: int = 512,
        record: bool = False,
        seed: Optional[int] = None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}; valid: 'rgb_array' or None")
        path, text, sets = _native_args(scenario, set, max_steps)
        self._env = _native.Env(
            path, text, sets, method, planner, obs_size, float(view), float(log_floor),
            _weights(rewards), policy_returns, record,
        )
        self._obs_size = obs_size
        self.render_mode = render_mode
        self.render_size = render_size
        self.possible_agents = [f"uav_{i}" for i in range(self._env.agents)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._worlds = _Worlds(self._env.world_seed if seed is None else int(seed))
        self._obs_space = _obs_space(self._env, (), obs_size)
        self._act_space = spaces.Discrete(8)
        name, w, h, steps = self._env.info()
        self.method, self.width, self.height, self.max_steps = name, w, h, steps
        self._started = False

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _observations(self, maps, state, mask) -> dict[str, dict]:
        return {
            a: {"map": maps[i], "state": state[i], "action_mask": mask[i]}
            for a, i in ((a, self._index[a]) for a in self.agents)
        }

    def _infos(self, illegal=None) -> dict[str, dict]:
        controlled = self._env.controlled()
        modes = self._env.modes()
        out = {}
        for a in self.agents:
            i = self._index[a]
            out[a] = {"controlled": controlled[i], "mode": modes[i]}
            if illegal is not None:
                out[a]["illegal"] = bool(illegal[i])
        return out

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        _reset(self._env, self._worlds, seed, options)
        self.agents = list(self.possible_agents)
        self._started = True
        maps, state, mask = self._env.observe()
        return self._observations(maps, state, mask), self._infos()

    def step(self, actions: dict[str, Any]):
        if not self._started:
            raise RuntimeError("step() before reset()")
        live = list(self.agents)
        acts = np.full(len(self.possible_agents), -1, dtype=np.int64)
        for a, v in actions.items():
            if a not in self._index:
                raise ValueError(f"actions: unknown agent {a!r}; agents: {', '.join(live)}")
            acts[self._index[a]] = int(v)
        maps, state, mask, rew, _team, term, illegal, ended, timed_out = self._env.step(acts)
        obs = {a: {"map": maps[self._index[a]], "state": state[self._index[a]],
                   "action_mask": mask[self._index[a]]} for a in live}
        rewards = {a: float(rew[self._index[a]]) for a in live}
        terminations = {a: bool(term[self._index[a]]) for a in live}
        truncations = {a: bool(timed_out) and not terminations[a] for a in live}
        if ended and not timed_out:
            terminations = {a: True for a in live}
        infos = {}
        controlled = self._env.controlled()
        modes = self._env.modes()
        for a in live:
            i = self._index[a]
            infos[a] = {"controlled": controlled[i], "mode": modes[i], "illegal": bool(illegal[i])}
        self.agents = [a for a in live if not (terminations[a] or truncations[a])]
        return obs, rewards, terminations, truncations, infos

    def expert_actions(self) -> dict[str, int]:
        """The built-in planner's action for each live agent at this decision point (0 for an
        agent not controlled)."""
        e = self._env.expert()
        return {a: max(int(e[self._index[a]]), 0) for a in self.agents}

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without render_mode: pass render_mode='rgb_array'")
            return None
        return self._env.render(self.render_size)

    def state(self) -> np.ndarray:
        """The whole map as an RGB image (the global state)."""
        return self._env.render(self.render_size)

    def close(self):
        pass

    @property
    def world_seed(self) -> int:
        """The current world's seed (``swarmsearch run --seed`` with it flies the same world)."""
        return self._env.world_seed

    @property
    def step_index(self) -> int:
        """The step being decided."""
        return self._env.step_index

    def summary(self) -> Optional[dict]:
        """The finished mission, as :func:`swarmsearch.run` returns it (``record=True`` for its
        series); ``None`` before the end."""
        out = self._env.summary()
        if out is not None:
            out["tracks"]["mode"] = np.array(out["tracks"]["mode"], dtype=str)
        return out

    def tracks_csv(self) -> Optional[bytes]:
        """The finished mission's ``tracks.csv`` bytes, as ``swarmsearch run`` writes them
        (``record=True``); ``None`` before the end."""
        return self._env.tracks_csv()


def parallel_env(scenario: ScenarioLike = "paper", **kwargs) -> SwarmSearchParallelEnv:
    """The PettingZoo ``ParallelEnv`` (see :class:`SwarmSearchParallelEnv`)."""
    return SwarmSearchParallelEnv(scenario, **kwargs)


class SwarmSearchEnv(gymnasium.Env):
    """The Gymnasium ``Env`` with centralised control: one ``MultiDiscrete([8] * N_uav)``
    action moves every UAV; the observation stacks the agents' (``map`` (N_uav, 6, S, S),
    ``state`` (N_uav, 14), ``action_mask`` (N_uav, 8)); the reward is the team's.
    ``terminated`` when the mission ends (every UAV landed or lost), ``truncated`` at
    max_steps. ``info``: ``controlled``, ``illegal``, ``agent_rewards``, ``world_seed``.
    Arguments as :class:`SwarmSearchParallelEnv`'s.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: ScenarioLike = "paper",
        method: Optional[str] = None,
        planner: Optional[str] = None,
        set: SetLike = None,
        obs_size: int = 21,
        view: float = 210.0,
        log_floor: float = -30.0,
        rewards: Optional[dict] = None,
        policy_returns: bool = False,
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        render_size: int = 512,
        record: bool = False,
        seed: Optional[int] = None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}; valid: 'rgb_array' or None")
        path, text, sets = _native_args(scenario, set, max_steps)
        self._env = _native.Env(
            path, text, sets, method, planner, obs_size, float(view), float(log_floor),
            _weights(rewards), policy_returns, record,
        )
        n = self._env.agents
        self.n_agents = n
        self.render_mode = render_mode
        self.render_size = render_size
        self.observation_space = _obs_space(self._env, (n,), obs_size)
        self.action_space = spaces.MultiDiscrete(np.full(n, 8, dtype=np.int64))
        self._worlds = _Worlds(self._env.world_seed if seed is None else int(seed))
        name, w, h, steps = self._env.info()
        self.method, self.width, self.height, self.max_steps = name, w, h, steps

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        _reset(self._env, self._worlds, seed, options)
        maps, state, mask = self._env.observe()
        info = {"controlled": np.array(self._env.controlled()), "world_seed": np.uint64(self._env.world_seed)}
        return {"map": maps, "state": state, "action_mask": mask}, info

    def step(self, action):
        acts = np.asarray(action, dtype=np.int64).reshape(-1)
        maps, state, mask, rew, team, _term, illegal, ended, timed_out = self._env.step(acts)
        info = {
            "controlled": np.array(self._env.controlled()),
            "illegal": illegal,
            "agent_rewards": rew,
            "world_seed": np.uint64(self._env.world_seed),
        }
        obs = {"map": maps, "state": state, "action_mask": mask}
        return obs, float(team), bool(ended and not timed_out), bool(timed_out), info

    def expert_actions(self) -> np.ndarray:
        """The built-in planner's actions at this decision point (0 where not controlled)."""
        return np.maximum(self._env.expert(), 0)

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without render_mode: pass render_mode='rgb_array'")
            return None
        return self._env.render(self.render_size)

    @property
    def world_seed(self) -> int:
        return self._env.world_seed

    def summary(self) -> Optional[dict]:
        out = self._env.summary()
        if out is not None:
            out["tracks"]["mode"] = np.array(out["tracks"]["mode"], dtype=str)
        return out

    def tracks_csv(self) -> Optional[bytes]:
        return self._env.tracks_csv()


try:  # Gymnasium >= 1.1
    from gymnasium.vector import AutoresetMode as _AutoresetMode

    _NEXT_STEP: Any = _AutoresetMode.NEXT_STEP
except ImportError:  # pragma: no cover - older Gymnasium
    _NEXT_STEP = "NextStep"


class SwarmSearchVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` missions stepped in Rust threads (``threads``, default every core) in one
    call with the GIL released: Gymnasium's vector API over :class:`SwarmSearchEnv`'s spaces.

    Autoreset is Gymnasium's next-step mode: the step after a sub-environment's mission ends
    resets it (its actions ignored, reward 0). ``reset(seed=s)``: environment ``i`` flies
    world ``i`` of the batch with base seed ``s``, then worlds ``N + ...`` in the order they
    finish (the next unflown world of the batch each time).
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": _NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 16,
        scenario: ScenarioLike = "paper",
        method: Optional[str] = None,
        planner: Optional[str] = None,
        set: SetLike = None,
        obs_size: int = 21,
        view: float = 210.0,
        log_floor: float = -30.0,
        rewards: Optional[dict] = None,
        policy_returns: bool = False,
        max_steps: Optional[int] = None,
        threads: Optional[int] = None,
        seed: Optional[int] = None,
        render_mode: Optional[str] = None,
        render_size: int = 512,
    ):
        path, text, sets = _native_args(scenario, set, max_steps)
        self._env = _native.VecEnv(
            path, text, sets, num_envs, method, planner, obs_size, float(view),
            float(log_floor), _weights(rewards), policy_returns, threads, seed,
        )
        n = self._env.agents_per_env
        self.num_envs = num_envs
        self.n_agents = n
        self.render_mode = render_mode
        self.render_size = render_size
        self.single_observation_space = _obs_space(self._env, (n,), obs_size)
        self.single_action_space = spaces.MultiDiscrete(np.full(n, 8, dtype=np.int64))
        self.observation_space = _obs_space(self._env, (num_envs, n), obs_size)
        self.action_space = spaces.MultiDiscrete(np.full((num_envs, n), 8, dtype=np.int64))
        self._base = self._env.world_seeds()[0] if seed is None else int(seed)
        self._seeded_base = seed

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._base = int(seed)
        elif self._seeded_base is not None:
            self._base = int(self._seeded_base)
        maps, state, mask = self._env.reset(self._base)
        return {"map": maps, "state": state, "action_mask": mask}, {
            "world_seed": np.array(self._env.world_seeds(), dtype=np.uint64)
        }

    def step(self, actions):
        acts = np.ascontiguousarray(actions, dtype=np.int64).reshape(-1)
        (maps, state, mask), rew, team, _term, illegal, ended, timed_out, was_reset = (
            self._env.step(acts)
        )
        terminated = ended & ~timed_out
        info = {
            "illegal": illegal,
            "agent_rewards": rew,
            "was_reset": was_reset,
            "world_seed": np.array(self._env.world_seeds(), dtype=np.uint64),
        }
        obs = {"map": maps, "state": state, "action_mask": mask}
        return obs, team, terminated, timed_out.copy(), info

    def expert_actions(self) -> np.ndarray:
        """The built-in planner's actions (env, agent) at this decision point (0 where not
        controlled)."""
        return np.maximum(self._env.expert(), 0)

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(0, self.render_size)

    def close_extras(self, **kwargs):
        pass


__all__ = [
    "parallel_env",
    "SwarmSearchParallelEnv",
    "SwarmSearchEnv",
    "SwarmSearchVectorEnv",
    "DEFAULT_REWARDS",
    "CHANNELS",
    "STATE",
]
