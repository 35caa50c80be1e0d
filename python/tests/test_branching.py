"""Branching a mission (issue 27, item 7): clone() and copy.deepcopy give the same future from
the same actions; pickling says to clone."""

import copy
import pickle

import numpy as np
import pytest

from swarmsearch.env import SwarmSearchEnv, parallel_env


def random_actions(rng, env):
    return {a: int(rng.integers(8)) for a in env.agents}


def trace(env, rng, steps):
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        obs, rew, term, trunc, info = env.step(random_actions(rng, env))
        out.append((sorted(rew.items()), sorted(term.items()), sorted(trunc.items()),
                    [obs[a]["map"].copy() for a in sorted(obs)],
                    [obs[a]["action_mask"].copy() for a in sorted(obs)],
                    sorted((a, i["illegal"]) for a, i in info.items())))
    return out


def same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x[0] == y[0] and x[1] == y[1] and x[2] == y[2] and x[5] == y[5]
        assert all(np.array_equal(p, q) for p, q in zip(x[3], y[3]))
        assert all(np.array_equal(p, q) for p, q in zip(x[4], y[4]))


@pytest.mark.parametrize("how", ["clone", "deepcopy"])
def test_a_clone_has_the_same_future_from_the_same_actions(how):
    env = parallel_env("small", obs_size=9, view=60, record=True, set={"uavs.resource": 200.0})
    env.reset(seed=3)
    rng = np.random.default_rng(1)
    trace(env, rng, 40)
    twin = env.clone() if how == "clone" else copy.deepcopy(env)
    assert twin is not env and twin.agents == env.agents and twin.agents is not env.agents
    assert twin.step_index == env.step_index and twin.world_seed == env.world_seed
    assert np.array_equal(twin.state(), env.state())
    # Stepping the twin first leaves the original untouched: the same actions, the same future.
    future = trace(twin, np.random.default_rng(2), 400)
    assert len(future) > 100 and not twin.agents, "flown to the mission's end"
    same(trace(env, np.random.default_rng(2), 400), future)
    assert env.tracks_csv() == twin.tracks_csv() is not None
    s1, s2 = env.summary(), twin.summary()
    for key in ("captured", "coverage", "tpm_search_rate", "steps", "overridden_share", "lost"):
        assert s1[key] == s2[key], key
    assert np.array_equal(s1["series"]["coverage"], s2["series"]["coverage"])
    # ... and the worlds of the next resets.
    env.reset()
    twin.reset()
    assert env.world_seed == twin.world_seed


def test_a_clone_branches():
    # Two different continuations from one decision point: each equals the original's own
    # continuation with its actions, and they differ.
    env = parallel_env("small", obs_size=9, view=60)
    env.reset(seed=8)
    trace(env, np.random.default_rng(0), 25)
    a, b = env.clone(), env.clone()
    ta = trace(a, np.random.default_rng(5), 60)
    tb = trace(b, np.random.default_rng(6), 60)
    assert any(x[0] != y[0] for x, y in zip(ta, tb)) or \
        any(not np.array_equal(p, q) for x, y in zip(ta, tb) for p, q in zip(x[3], y[3]))
    same(trace(env, np.random.default_rng(6), 60), tb)


def test_the_gymnasium_env_clones():
    env = SwarmSearchEnv("small", obs_size=9, view=60)
    env.reset(seed=5)
    for _ in range(30):
        env.step(env.action_space.sample())
    twin = copy.deepcopy(env)
    assert np.array_equal(env.np_random.integers(1 << 30, size=4), twin.np_random.integers(1 << 30, size=4))
    rng = np.random.default_rng(3)
    acts = [rng.integers(8, size=4) for _ in range(50)]
    for a in acts:
        o1, r1, t1, u1, i1 = env.step(a)
        o2, r2, t2, u2, i2 = twin.step(a)
        assert np.array_equal(o1["map"], o2["map"]) and r1 == r2 and (t1, u1) == (t2, u2)
        assert np.array_equal(i1["illegal"], i2["illegal"])


def test_pickle_says_to_clone():
    for env in (parallel_env("small", obs_size=5, view=20), SwarmSearchEnv("small", obs_size=5, view=20)):
        with pytest.raises(TypeError, match=r"cannot be pickled.*env\.clone\(\)"):
            pickle.dumps(env)
