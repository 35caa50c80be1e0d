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

**Contract.** An action outside the action space (not an integer 0..7, an action for a
terminated agent, an array of another shape) is a ``ValueError`` naming the agent and the
value; an in-space move that eq. (2) forbids is replaced and penalised. ``step()`` before
``reset()`` or after the episode's end raises :class:`ResetNeeded`; after ``close()`` every call
raises :class:`EnvClosed`. ``reset`` checks its seed (an integer in [0, 2^64)) and options.
``action_masks()`` gives the masks as masked-PPO libraries take them; the PettingZoo env's
``state()`` is a compact global state (``state_space``) for a centralised critic. ``clone()`` (and
``copy.deepcopy``) branch a mission: the copy has the same future from the same actions.

**Expert.** ``expert_actions()`` gives what the built-in planner (``planner``, default the
scenario's: the paper's ACO/APF) does at this decision point: flying its actions reproduces
``swarmsearch run`` with that planner, track for track (0 for agents not controlled).
"""

from __future__ import annotations

import copy
import os
import warnings
from typing import Any, Mapping, Optional

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import _native
from ._args import ScenarioLike, SetLike, integer, optional_integer, scenario_source, set_args

CHANNELS, STATE = (tuple(x) for x in _native.layout())
"""The names of the map channels and of the own-state entries."""

PROGRESS: tuple[str, ...] = ("coverage", "captured_share", "searched_share", "time")
"""The mission-level entries at the end of :meth:`SwarmSearchParallelEnv.state`: r_cov (eq. 16),
the share of targets captured, the share of the initial probability mass searched (0 when the
``search`` reward is 0), step / max_steps."""

DEFAULT_REWARDS: dict[str, float] = {
    "capture": 1.0,
    "search": 1.0,
    "coverage": 0.0,
    "step": 0.0,
    "illegal": -0.1,
    "lost": -1.0,
}
"""The reward's weights by default (see the module docs)."""

N_MOVES = 8
"""Actions per agent: ``Discrete(8)``, action ``a`` moves by ``swarmsearch.MOVES[a]``."""

_STATE_LOW = np.array([0, -1, -1, 0, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0], dtype=np.float32)
_STATE_HIGH = np.array([1, 1, 1, 10, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], dtype=np.float32)

_RESET_OPTIONS = ("world", "world_seed")


class ResetNeeded(gymnasium.error.ResetNeeded, RuntimeError):
    """``step()`` before ``reset()``, or after the episode ended: every env raises it (a
    ``RuntimeError`` and Gymnasium's ``ResetNeeded``)."""


class EnvClosed(gymnasium.error.ClosedEnvironmentError, RuntimeError):
    """A call on an environment after its ``close()``."""


_CLOSED = "the environment is closed (close() was called): build a new one"


class _Closed:
    """Stands in for a closed environment's native side: any use raises :class:`EnvClosed`."""

    def __getattr__(self, name):
        raise EnvClosed(_CLOSED)


def _check_open(env) -> None:
    if isinstance(env._env, _Closed):
        raise EnvClosed(_CLOSED)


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
        sets.append(f"max_steps={integer('max_steps', max_steps, 1, 2**32 - 1)}")
    return path, text, sets


def _options(options, allowed=_RESET_OPTIONS, strict=True) -> dict:
    """`reset`'s options, checked: a dict of known keys with valid values. An unknown key is a
    ValueError, or with ``strict=False`` a warning (PettingZoo's own API test resets with
    ``options={"options": 1}``)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(
            f"options: expected a dict ({', '.join(map(repr, allowed))}), "
            f"not {type(options).__name__}"
        )
    unknown = [k for k in options if k not in allowed]
    if unknown:
        msg = f"options: unknown key {unknown[0]!r}; this env takes {', '.join(map(repr, allowed))}"
        if strict:
            raise ValueError(msg)
        warnings.warn(msg + " (ignored)", stacklevel=3)
    out = {}
    if "world" in options and "world_seed" in options:
        raise ValueError("options: give 'world' (a world of the batch) or 'world_seed', not both")
    if "world" in options:
        out["world"] = integer("options['world']", options["world"], 0, 2**32 - 1)
    if "world_seed" in options:
        out["world_seed"] = integer("options['world_seed']", options["world_seed"])
    return out


def _seed(seed) -> Optional[int]:
    return optional_integer("seed", seed)


class _Worlds:
    """Which world the next reset flies (see the module docs, "Worlds and seeds")."""

    def __init__(self, base: int):
        self.base = base
        self.next = 0

    def choose(self, seed: Optional[int], options: dict) -> tuple[str, int, int]:
        if seed is not None:
            self.base = seed
            self.next = 0
        if "world_seed" in options:
            return "seed", options["world_seed"], 0
        if "world" in options:
            self.next = options["world"]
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
            "action_mask": spaces.Box(0, 1, lead + (N_MOVES,), dtype=np.int8),
        }
    )


def _state_space(n: int) -> spaces.Box:
    low = np.concatenate([np.tile(_STATE_LOW, n), np.zeros(len(PROGRESS), np.float32)])
    high = np.concatenate([np.tile(_STATE_HIGH, n), np.ones(len(PROGRESS), np.float32)])
    return spaces.Box(low, high, dtype=np.float32)


# --- actions -------------------------------------------------------------------------------


def _outside(agent: str, v: Any) -> ValueError:
    return ValueError(
        f"action for {agent}: {v!r} is not in the action space Discrete({N_MOVES}): give an "
        f"integer 0..{N_MOVES - 1} (the move swarmsearch.MOVES[a])"
    )


def _one_action(agent: str, v: Any) -> int:
    """An agent's action, checked against ``Discrete(8)`` (as ``Discrete.contains`` does: an
    integer, or a 0-d integer array)."""
    if isinstance(v, (bool, np.bool_)):
        raise _outside(agent, v)
    if isinstance(v, np.ndarray) and v.shape == () and v.dtype.kind in "iu":
        v = v[()]
    if isinstance(v, (int, np.integer)):
        a = int(v)
        if 0 <= a < N_MOVES:
            return a
    raise _outside(agent, v)


def _action_array(actions: Any, shape: tuple[int, ...], name) -> np.ndarray:
    """A centralised action array, checked: integers 0..7 of exactly ``shape``; ``name(index)``
    says whose an entry is."""
    try:
        a = np.asarray(actions)
    except ValueError as e:  # ragged nesting
        raise ValueError(f"actions: not an array of shape {shape}: {e}") from None
    if a.dtype.kind not in "iu":
        if a.shape == shape:
            # Name the first entry that is no move at all (2.7, NaN, '3', 9.0, {}).
            for i, v in enumerate(a.reshape(-1)):
                whole = isinstance(v, (float, np.floating)) and float(v).is_integer()
                if not (whole and 0 <= v < N_MOVES):
                    _one_action(name(np.unravel_index(i, shape)), v)
        raise ValueError(
            f"actions: {a.dtype} array of shape {a.shape}; the action space takes integers "
            f"0..{N_MOVES - 1} of shape {shape} (cast whole numbers with .astype(int))"
        )
    if a.shape != shape:
        raise ValueError(
            f"actions: shape {a.shape}, expected {shape} (the action space's: "
            f"{'(envs, agents)' if len(shape) == 2 else '(agents,)'})"
        )
    bad = (a < 0) | (a >= N_MOVES)
    if bad.any():
        i = tuple(int(x) for x in np.argwhere(bad)[0])
        raise _outside(name(i), int(a[i]))
    return np.ascontiguousarray(a, dtype=np.int64)


def _mask_for_libraries(mask: np.ndarray) -> np.ndarray:
    """Action masks as masked-PPO libraries take them: bool, and all True for an agent whose
    action is ignored (not controlled: its observed mask is all zeros)."""
    m = mask.astype(bool)
    m[~m.any(axis=-1)] = True
    return m


def _usable_cores() -> int:
    """The cores this process may run on (its affinity), not the machine's."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _busy_cores() -> float:
    """The other runnable work on the machine: the 1-minute load average (0 where unknown)."""
    try:
        return max(0.0, os.getloadavg()[0])
    except (AttributeError, OSError):  # pragma: no cover - not Unix
        return 0.0


def choose_threads(threads: Optional[int], num_envs: int) -> int:
    """The vectorised env's thread count for ``threads=``: at most what can help (the
    environments, the cores this process may use: its affinity), with a warning above.

    ``None`` (the default): the usable cores the machine's load leaves free, rounded, at least
    1 and at most that cap: with 2 cores, 2 threads on an idle machine and 1 once one other
    process keeps a core busy (a helper thread that has to share its core with another process
    leaves the step waiting for it: measured, 2 threads were then slower than 1; see
    ``docs/PYTHON.md``, "Threads"). Any thread count gives the same results."""
    cap = max(1, min(num_envs, _usable_cores()))
    if threads is None:
        return max(1, min(cap, _usable_cores() - int(_busy_cores() + 0.5)))
    t = integer("threads", threads, 1, 2**31 - 1)
    if t > cap:
        warnings.warn(
            f"threads={t}: more than can help ({num_envs} environments, {_usable_cores()} usable "
            f"cores); using {cap}",
            stacklevel=3,
        )
        return cap
    return t


# --- the environments ------------------------------------------------------------------------


def _clone_into(new, old, copied: tuple[str, ...]):
    """``new``: ``old``'s attributes, the native mission forked, ``copied`` ones deep-copied."""
    new.__dict__.update(old.__dict__)
    new._env = old._env.fork()
    for name in copied:
        if name in old.__dict__:
            new.__dict__[name] = copy.deepcopy(old.__dict__[name])
    return new


_PICKLE = (
    "{} cannot be pickled (its mission lives in the Rust simulator): use env.clone() (or "
    "copy.deepcopy(env)) to branch it, or rebuild it from its arguments and reset it onto "
    "options={{'world_seed': env.world_seed}}"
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

    metadata = {
        "name": "swarmsearch_v0",
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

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
        obs_size = integer("obs_size", obs_size)
        self.render_size = integer("render_size", render_size, 1)
        self._env = _native.Env(
            path, text, sets, method, planner, obs_size, float(view), float(log_floor),
            _weights(rewards), policy_returns, record,
        )
        self._obs_size = obs_size
        self.render_mode = render_mode
        self.possible_agents = [f"uav_{i}" for i in range(self._env.agents)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._worlds = _Worlds(self._env.world_seed if seed is None else _seed(seed))
        self._obs_space = _obs_space(self._env, (), obs_size)
        self._act_space = spaces.Discrete(N_MOVES)
        self.state_space = _state_space(len(self.possible_agents))
        name, w, h, steps = self._env.info()
        self.method, self.width, self.height, self.max_steps = name, w, h, steps
        self._started = False
        self._last_state: Optional[np.ndarray] = None
        self._last_mask: Optional[np.ndarray] = None

    # The spaces are the instance's own (an lru_cache on the method kept every env alive).
    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _observations(self, maps, state, mask, agents) -> dict[str, dict]:
        self._last_state, self._last_mask = state, mask
        return {
            a: {"map": maps[i], "state": state[i], "action_mask": mask[i]}
            for a, i in ((a, self._index[a]) for a in agents)
        }

    def _infos(self, agents, illegal=None) -> dict[str, dict]:
        controlled = self._env.controlled()
        modes = self._env.modes()
        out = {}
        for a in agents:
            i = self._index[a]
            out[a] = {"controlled": controlled[i], "mode": modes[i]}
            if illegal is not None:
                out[a]["illegal"] = bool(illegal[i])
        return out

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        _reset(self._env, self._worlds, _seed(seed), _options(options, strict=False))
        self.agents = list(self.possible_agents)
        self._started = True
        maps, state, mask = self._env.observe()
        return self._observations(maps, state, mask, self.agents), self._infos(self.agents)

    def _actions(self, actions: Mapping[str, Any]) -> np.ndarray:
        if not isinstance(actions, Mapping):
            raise ValueError(
                f"actions: expected a dict of agent -> action, not {type(actions).__name__}"
            )
        acts = np.full(len(self.possible_agents), -1, dtype=np.int64)
        live = self.agents
        for a, v in actions.items():
            if a not in self._index:
                raise ValueError(f"actions: unknown agent {a!r}; agents: {', '.join(live)}")
            if a not in live:
                raise ValueError(
                    f"action for {a}: the agent has terminated (its UAV is "
                    f"{self._env.modes()[self._index[a]]}); give actions for env.agents only"
                )
            acts[self._index[a]] = _one_action(a, v)
        return acts

    def step(self, actions: dict[str, Any]):
        _check_open(self)
        if not self._started:
            raise ResetNeeded("step() before reset()")
        if not self.agents:
            raise ResetNeeded("step() after every agent is done: call reset()")
        acts = self._actions(actions)
        live = list(self.agents)
        maps, state, mask, rew, _team, term, illegal, ended, timed_out = self._env.step(acts)
        obs = self._observations(maps, state, mask, live)
        rewards = {a: float(rew[self._index[a]]) for a in live}
        terminations = {a: bool(term[self._index[a]]) for a in live}
        truncations = {a: bool(timed_out) and not terminations[a] for a in live}
        if ended and not timed_out:
            terminations = {a: True for a in live}
        infos = self._infos(live, illegal)
        self.agents = [a for a in live if not (terminations[a] or truncations[a])]
        return obs, rewards, terminations, truncations, infos

    def expert_actions(self) -> dict[str, int]:
        """The built-in planner's action for each live agent at this decision point (0 for an
        agent not controlled)."""
        e = self._env.expert()
        return {a: max(int(e[self._index[a]]), 0) for a in self.agents}

    def action_masks(self) -> dict[str, np.ndarray]:
        """Each live agent's action mask for masked policies (``bool``, (8,)): the moves eq. (2)
        allows; all True for an agent whose action is ignored (not controlled)."""
        if self._last_mask is None:
            raise ResetNeeded("action_masks() before reset()")
        m = _mask_for_libraries(self._last_mask)
        return {a: m[self._index[a]] for a in self.agents}

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without render_mode: pass render_mode='rgb_array'")
            return None
        return self._env.render(self.render_size)

    def state(self) -> np.ndarray:
        """The global state for a centralised critic (``state_space``: float32,
        ``N_uav * 14 + 4``): every agent's own-state vector (``STATE``, landed and lost ones
        included, in ``possible_agents`` order), then the mission's ``PROGRESS`` (coverage, share
        of targets captured, share of the probability mass searched, step / max_steps).
        ``render()`` gives the whole map as an image."""
        if self._last_state is None:
            raise ResetNeeded("state() before reset()")
        return np.concatenate(
            [self._last_state.reshape(-1), np.asarray(self._env.progress(), dtype=np.float32)]
        )

    def close(self):
        """Release the mission; every later call raises :class:`EnvClosed`."""
        self._env = _Closed()
        self.agents = []

    def clone(self) -> "SwarmSearchParallelEnv":
        """An independent copy at this decision point: stepped with the same actions, it has
        the same future as this env (observations, rewards, worlds of later resets), bit for
        bit. Its mission is rebuilt on the same prepared world and the moves flown so far are
        replayed through the core (no observation is computed for them): the cost of a reset
        plus about a third of a step per step flown (docs/PYTHON.md, "Branching")."""
        return _clone_into(
            object.__new__(type(self)), self,
            ("agents", "_worlds", "_obs_space", "_act_space", "state_space", "_last_state",
             "_last_mask"),
        )

    def __deepcopy__(self, memo):
        return self.clone()

    def __getstate__(self):
        raise TypeError(_PICKLE.format(type(self).__name__))

    @property
    def world_seed(self) -> int:
        """The current world's seed (``swarmsearch run --seed`` with it flies the same world)."""
        return self._env.world_seed

    @property
    def step_index(self) -> int:
        """The step being decided."""
        return self._env.step_index

    def summary(self, planner: Optional[str] = "external") -> Optional[dict]:
        """The finished mission, as :func:`swarmsearch.run` returns it (``record=True`` for its
        series); ``None`` before the end. ``planner`` names who flew it in the summary's
        ``planner`` and ``method`` (``prior+planner``): by default ``"external"``, the core's
        name for a host's planner; ``None`` keeps the built-in planner's (the expert's) name,
        right only when the expert's actions were flown."""
        out = self._env.summary(planner)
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
    Arguments as :class:`SwarmSearchParallelEnv`'s. Registered as
    ``gymnasium.make("swarmsearch/SwarmSearch-v0", scenario=...)``.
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
        obs_size = integer("obs_size", obs_size)
        self.render_size = integer("render_size", render_size, 1)
        self._env = _native.Env(
            path, text, sets, method, planner, obs_size, float(view), float(log_floor),
            _weights(rewards), policy_returns, record,
        )
        n = self._env.agents
        self.n_agents = n
        self.agent_names = [f"uav_{i}" for i in range(n)]
        self.render_mode = render_mode
        self.observation_space = _obs_space(self._env, (n,), obs_size)
        self.action_space = spaces.MultiDiscrete(np.full(n, N_MOVES, dtype=np.int64))
        self._worlds = _Worlds(self._env.world_seed if seed is None else _seed(seed))
        name, w, h, steps = self._env.info()
        self.method, self.width, self.height, self.max_steps = name, w, h, steps
        self._running = False
        self._last_mask: Optional[np.ndarray] = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = _seed(seed)
        options = _options(options)
        super().reset(seed=seed)
        _reset(self._env, self._worlds, seed, options)
        maps, state, mask = self._env.observe()
        self._running = True
        self._last_mask = mask
        info = {"controlled": np.array(self._env.controlled()), "world_seed": np.uint64(self._env.world_seed)}
        return {"map": maps, "state": state, "action_mask": mask}, info

    def step(self, action):
        _check_open(self)
        if not self._running:
            raise ResetNeeded(
                "step() before reset()" if self._last_mask is None
                else "step() after the episode ended: call reset()"
            )
        acts = _action_array(action, (self.n_agents,), lambda i: self.agent_names[i[0]])
        maps, state, mask, rew, team, _term, illegal, ended, timed_out = self._env.step(acts)
        self._last_mask = mask
        self._running = not ended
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

    def action_masks(self) -> np.ndarray:
        """The action mask as ``sb3_contrib``'s ``MaskablePPO`` takes it for a
        ``MultiDiscrete`` space: ``bool`` (N_uav * 8,), the moves eq. (2) allows each UAV, all
        True for a UAV whose action is ignored (not controlled)."""
        if self._last_mask is None:
            raise ResetNeeded("action_masks() before reset()")
        return _mask_for_libraries(self._last_mask).reshape(-1)

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without render_mode: pass render_mode='rgb_array'")
            return None
        return self._env.render(self.render_size)

    def close(self):
        """Release the mission; every later call raises :class:`EnvClosed`."""
        self._env = _Closed()
        self._running = False

    def clone(self) -> "SwarmSearchEnv":
        """An independent copy at this decision point with the same future from the same
        actions (see :meth:`SwarmSearchParallelEnv.clone`); ``np_random`` is copied too."""
        return _clone_into(
            object.__new__(type(self)), self,
            ("_worlds", "observation_space", "action_space", "_np_random", "_last_mask"),
        )

    def __deepcopy__(self, memo):
        return self.clone()

    def __getstate__(self):
        raise TypeError(_PICKLE.format(type(self).__name__))

    @property
    def world_seed(self) -> int:
        return self._env.world_seed

    def summary(self, planner: Optional[str] = "external") -> Optional[dict]:
        """See :meth:`SwarmSearchParallelEnv.summary`."""
        out = self._env.summary(planner)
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


OUTCOME: tuple[str, ...] = ("captured", "targets", "coverage", "episode_steps", "landed", "lost")
"""The per-episode outcome the vectorised env's ``info`` has for the environments whose
mission ended at a step (each with its ``_key`` mask)."""


class SwarmSearchVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` missions stepped in Rust threads (``threads``: see :func:`choose_threads`)
    in one call with the GIL released: Gymnasium's vector API over :class:`SwarmSearchEnv`'s
    spaces. Registered as ``gymnasium.make_vec("swarmsearch/SwarmSearch-v0", num_envs=N)``.

    Autoreset is Gymnasium's next-step mode: the step after a sub-environment's mission ends
    resets it (its actions ignored, reward 0). ``reset(seed=s)``: environment ``i`` flies
    world ``i`` of the batch with base seed ``s`` (``options={"world": w}``: world ``w + i``),
    then the batch's next unflown worlds in the order they finish.

    ``info`` has, for every environment, ``illegal``, ``agent_rewards``, ``was_reset``,
    ``world_seed``; for those whose mission ended at this step, the episode's ``OUTCOME``
    (``captured``, ``targets``, ``coverage``, ``episode_steps``, ``landed``, ``lost``) and
    ``episode_return`` (the team's); each key with its ``_key`` mask. (``episode`` is left to
    Gymnasium's ``RecordEpisodeStatistics``, which refuses an info that has it.)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": _NEXT_STEP}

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
        num_envs = integer("num_envs", num_envs, 1, 2**20)
        seed = _seed(seed)
        self.threads = choose_threads(threads, num_envs)
        path, text, sets = _native_args(scenario, set, max_steps)
        obs_size = integer("obs_size", obs_size)
        self.render_size = integer("render_size", render_size, 1)
        self._env = _native.VecEnv(
            path, text, sets, num_envs, method, planner, obs_size, float(view),
            float(log_floor), _weights(rewards), policy_returns, self.threads, seed,
        )
        n = self._env.agents_per_env
        self.num_envs = num_envs
        self.n_agents = n
        self.render_mode = render_mode
        self.single_observation_space = _obs_space(self._env, (n,), obs_size)
        self.single_action_space = spaces.MultiDiscrete(np.full(n, N_MOVES, dtype=np.int64))
        self.observation_space = _obs_space(self._env, (num_envs, n), obs_size)
        self.action_space = spaces.MultiDiscrete(np.full((num_envs, n), N_MOVES, dtype=np.int64))
        self._base = self._env.world_seeds()[0] if seed is None else seed
        self._seeded_base = seed
        self._started = False
        self._last_mask: Optional[np.ndarray] = None
        self._returns = np.zeros(num_envs, dtype=np.float64)
        self._lengths = np.zeros(num_envs, dtype=np.int64)
        self._all = np.ones(num_envs, dtype=bool)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = _seed(seed)
        options = _options(options, allowed=("world",))
        if seed is not None:
            self._base = seed
        elif self._seeded_base is not None:
            self._base = int(self._seeded_base)
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        maps, state, mask = self._env.reset(self._base, options.get("world", 0))
        self._started = True
        self._last_mask = mask
        self._returns[:] = 0
        self._lengths[:] = 0
        world_seed = np.array(self._env.world_seeds(), dtype=np.uint64)
        return {"map": maps, "state": state, "action_mask": mask}, {
            "world_seed": world_seed, "_world_seed": self._all.copy()
        }

    def step(self, actions):
        _check_open(self)
        if not self._started:
            raise ResetNeeded("step() before reset()")
        acts = _action_array(
            actions, (self.num_envs, self.n_agents), lambda i: f"env {i[0]}, uav_{i[1]}"
        )
        (maps, state, mask), rew, team, _term, illegal, ended, timed_out, was_reset = (
            self._env.step(acts)
        )
        self._last_mask = mask
        self._returns[was_reset] = 0
        self._lengths[was_reset] = 0
        flown = ~was_reset
        self._returns[flown] += team[flown]
        self._lengths[flown] += 1
        terminated = ended & ~timed_out
        everyone = self._all
        info: dict[str, Any] = {
            "illegal": illegal, "_illegal": everyone.copy(),
            "agent_rewards": rew, "_agent_rewards": everyone.copy(),
            "was_reset": was_reset, "_was_reset": everyone.copy(),
            "world_seed": np.array(self._env.world_seeds(), dtype=np.uint64),
            "_world_seed": everyone.copy(),
        }
        if ended.any():
            for key, col in zip(OUTCOME, self._env.outcomes()):
                info[key] = np.where(ended, np.asarray(col), 0)
                info[f"_{key}"] = ended.copy()
            info["episode_return"] = np.where(ended, self._returns, 0.0)
            info["_episode_return"] = ended.copy()
        obs = {"map": maps, "state": state, "action_mask": mask}
        return obs, team, terminated, timed_out.copy(), info

    def expert_actions(self) -> np.ndarray:
        """The built-in planner's actions (env, agent) at this decision point (0 where not
        controlled)."""
        return np.maximum(self._env.expert(), 0)

    def action_masks(self) -> np.ndarray:
        """Each environment's action mask for masked PPO: ``bool`` (num_envs, N_uav * 8), as
        :meth:`SwarmSearchEnv.action_masks`."""
        if self._last_mask is None:
            raise ResetNeeded("action_masks() before reset()")
        return _mask_for_libraries(self._last_mask).reshape(self.num_envs, -1)

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(0, self.render_size)

    def close_extras(self, **kwargs):
        """Stop the threads (joined) and free the missions; later calls raise
        :class:`EnvClosed`."""
        if not isinstance(self._env, _Closed):
            self._env.close()
        self._env = _Closed()
        self._started = False

    def __getstate__(self):
        raise TypeError(
            f"{type(self).__name__} cannot be pickled (its missions live in the Rust "
            "simulator): rebuild it from its arguments (with the same seed, it flies the same "
            "worlds); to branch one mission, clone a single SwarmSearchEnv"
        )


__all__ = [
    "parallel_env",
    "SwarmSearchParallelEnv",
    "SwarmSearchEnv",
    "SwarmSearchVectorEnv",
    "ResetNeeded",
    "EnvClosed",
    "choose_threads",
    "DEFAULT_REWARDS",
    "CHANNELS",
    "STATE",
    "PROGRESS",
    "OUTCOME",
    "N_MOVES",
]
