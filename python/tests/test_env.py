import json
"""The environments: the PettingZoo and Gymnasium API checks, seeding, the expert against the
command line, the action mask and the vectorised env."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import swarmsearch
import swarmsearch.env
from swarmsearch.env import (
    CHANNELS,
    STATE,
    SwarmSearchEnv,
    SwarmSearchVectorEnv,
    parallel_env,
)


def test_pettingzoo_parallel_api():
    parallel_api_test(parallel_env("small", max_steps=300), num_cycles=400)


def test_gymnasium_env_checker():
    # Through the registered id: with a spec, the checker also tries the other render modes.
    env = gymnasium.make("swarmsearch/SwarmSearch-v0", scenario="small", max_steps=200,
                         render_mode="rgb_array")
    check_env(env.unwrapped)


def test_spaces_and_layout():
    env = parallel_env("small", obs_size=15, view=60)
    obs, infos = env.reset(seed=1)
    assert env.agents == env.possible_agents == ["uav_0", "uav_1", "uav_2", "uav_3"]
    o = obs["uav_0"]
    assert o["map"].shape == (len(CHANNELS), 15, 15) and o["map"].dtype == np.float32
    assert o["state"].shape == (len(STATE),)
    assert o["action_mask"].dtype == np.int8
    assert env.observation_space("uav_0").contains(o)
    # The UAV's own mode is one-hot; the first takes off at once, later ones wait for their slot.
    st = o["state"]
    assert st[STATE.index("searching")] == 1.0 and sum(st[8:13]) == 1.0
    assert infos["uav_0"]["controlled"]
    assert st[STATE.index("resource")] == 1.0


def random_trajectory(seed, steps=150):
    env = parallel_env("paper")
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = []
    for _ in range(steps):
        acts = {a: int(rng.integers(8)) for a in env.agents}
        obs, rew, term, trunc, info = env.step(acts)
        out.append((sorted(rew.items()), [obs[a]["map"].copy() for a in sorted(obs)]))
        if not env.agents:
            break
    return env.world_seed, out


def test_same_seed_same_trajectory():
    seed_a, a = random_trajectory(11)
    seed_b, b = random_trajectory(11)
    seed_c, c = random_trajectory(12)
    assert seed_a == seed_b == swarmsearch.world_seed(11, 0) != seed_c
    assert len(a) == len(b)
    for (ra, ma), (rb, mb) in zip(a, b):
        assert ra == rb
        assert all(np.array_equal(x, y) for x, y in zip(ma, mb))
    assert any(ra != rc for (ra, _), (rc, _) in zip(a, c))


def test_resets_walk_the_batch_worlds():
    env = SwarmSearchEnv("small")
    _, info = env.reset(seed=5)
    seeds = [info["world_seed"]]
    for _ in range(2):
        seeds.append(env.reset()[1]["world_seed"])
    runs = swarmsearch.batch("small", methods=["mtpm"], runs=3, seed=5)
    assert seeds == runs["world_seed"].tolist()
    assert env.reset(options={"world": 1})[1]["world_seed"] == seeds[1]
    assert env.reset(options={"world_seed": 99})[1]["world_seed"] == 99


def fly_expert(env):
    while env.agents:
        env.step(env.expert_actions())
    return env


@pytest.mark.parametrize(
    "scenario,method,planner,seed",
    [
        ("paper", "mtpm", "aco_apf", 7),
        ("small", "tpm", "random", 3),
        ("small", "uniform", "aco_apf", 1),
        ("small", "uniform", "lawnmower", 2),
        ("small", "mtpm", "greedy", 4),
        ("small", "mtpm", "tour", 5),
    ],
)
def test_the_expert_flies_the_cli_mission(cli, tmp_path, scenario, method, planner, seed):
    out = tmp_path / "run"
    cli("run", scenario, "--method", method, "--planner", planner, "--seed", seed, "--out", out,
        "--no-report")
    env = parallel_env(scenario, method=method, planner=planner, record=True)
    env.reset(options={"world_seed": seed})
    fly_expert(env)
    assert env.tracks_csv() == (out / "tracks.csv").read_bytes()
    s = env.summary()
    # The core checks every move again as it applies it (against the cells the UAVs before it
    # have just moved to): the env counts the overrides the CLI's mission counts.
    cli_summary = json.loads((out / "summary.json").read_text())
    assert s["overridden_share"] == cli_summary["overridden_share"]
    assert s["captured"] == swarmsearch.run(scenario, method=method, planner=planner,
                                            seed=seed)["captured"]


def test_a_forbidden_action_is_replaced_counted_and_penalised():
    env = parallel_env("small", rewards={"search": 0.0, "capture": 0.0, "illegal": -0.5},
                       record=True)
    obs, _ = env.reset(seed=2)
    seen = 0
    changed = 0
    for _ in range(300):
        acts = {}
        for a in env.agents:
            mask = obs[a]["action_mask"]
            bad = np.flatnonzero(mask == 0)
            # A forbidden move where there is a choice; the one allowed (or forced) move else.
            acts[a] = int(bad[0]) if mask.sum() > 1 else int(np.argmax(mask))
        before = {a: obs[a]["action_mask"].copy() for a in env.agents}
        obs, rew, term, trunc, info = env.step(acts)
        for a, act in acts.items():
            m = before[a]
            forbidden = m.sum() > 1 and m[act] == 0
            # The mask is eq. (2) at the decision; the core checks again as it applies the
            # move, against the cells the UAVs before it have just moved to, so now and then a
            # UAV's neighbour has moved in (an allowed move replaced) or away (a masked one
            # accepted). Every replaced move is penalised.
            if info[a]["illegal"] != forbidden:
                changed += 1
            if info[a]["illegal"]:
                seen += 1
                assert rew[a] == pytest.approx(-0.5)
        if not env.agents:
            break
    assert seen > 50
    assert changed <= seen // 20, (changed, seen)


def test_the_policy_can_fly_the_return():
    env = SwarmSearchEnv("small", policy_returns=True, max_steps=3000)
    obs, info = env.reset(seed=4)
    returning = 0
    while True:
        obs, r, term, trunc, info = env.step(env.expert_actions())
        modes = obs["state"][:, STATE.index("returning")]
        returning += int(((modes == 1) & info["controlled"]).sum())
        if term or trunc:
            break
    assert returning > 10
    assert term


def test_vector_env_matches_single_envs():
    n = 3
    venv = SwarmSearchVectorEnv(num_envs=n, scenario="small", threads=2, max_steps=120)
    obs, info = venv.reset(seed=8)
    assert obs["map"].shape[:2] == (n, 4)
    assert venv.observation_space.contains(obs)
    singles = [SwarmSearchEnv("small", max_steps=120) for _ in range(n)]
    sobs = [e.reset(seed=8, options={"world": i})[0] for i, e in enumerate(singles)]
    assert info["world_seed"].tolist() == [e.world_seed for e in singles]
    for step in range(1, 121):
        acts = venv.expert_actions()
        o, r, term, trunc, info = venv.step(acts)
        assert not info["was_reset"].any()
        for i, e in enumerate(singles):
            so, sr, st, su, _ = e.step(acts[i])
            assert np.array_equal(so["map"], o["map"][i])
            assert np.array_equal(so["state"], o["state"][i])
            assert sr == pytest.approx(r[i])
            assert (st, su) == (term[i], trunc[i])
        assert trunc.all() == (step == 120)
    # Every environment hit max_steps at step 120: the next step resets them onto the batch's
    # next worlds (Gymnasium's next-step autoreset), ignoring the actions.
    o, r, term, trunc, info = venv.step(venv.expert_actions())
    assert info["was_reset"].all() and not r.any() and not (term | trunc).any()
    assert info["world_seed"].tolist() == [swarmsearch.world_seed(8, i) for i in range(n, 2 * n)]
    assert venv.observation_space.contains(o)
    # Those worlds were built ahead, beside the steps: each is the mission a single env resets
    # onto for that world, observation for observation.
    for i, e in enumerate(singles):
        so = e.reset(seed=8, options={"world": n + i})[0]
        assert np.array_equal(so["map"], o["map"][i])
        assert np.array_equal(so["state"], o["state"][i])
        assert np.array_equal(so["action_mask"], o["action_mask"][i])


def test_vector_env_is_the_same_on_any_thread_count(monkeypatch):
    # Through three autoresets each (max_steps=50): the worlds built ahead, the spinning helpers
    # and the work-stealing change no observation, reward or world. (Three threads even on a
    # machine with fewer cores, where threads= is otherwise capped.)
    monkeypatch.setattr(swarmsearch.env, "_usable_cores", lambda: 8)
    runs = []
    for threads in (1, 2, 3):
        venv = SwarmSearchVectorEnv(num_envs=3, scenario="small", threads=threads, max_steps=50)
        obs, info = venv.reset(seed=8)
        trace = [obs["map"].copy(), info["world_seed"].copy()]
        for _ in range(160):
            obs, r, term, trunc, info = venv.step(venv.expert_actions())
            trace += [obs["map"].copy(), obs["state"].copy(), r.copy(), info["world_seed"].copy()]
        runs.append(trace)
    assert info["world_seed"].tolist() == [swarmsearch.world_seed(8, i) for i in (9, 10, 11)]
    for other in runs[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(runs[0], other))


def test_render_and_bad_arguments():
    env = parallel_env("small", render_mode="rgb_array", render_size=100)
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.shape == (100, 100, 3)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 5
    with pytest.raises(ValueError, match="obs_size"):
        parallel_env("small", obs_size=0)
    with pytest.raises(ValueError, match="rewards"):
        parallel_env("small", rewards={"captures": 1})
    with pytest.raises(ValueError, match="render_mode"):
        parallel_env("small", render_mode="human")
    with pytest.raises(ValueError, match="uavs.count"):
        parallel_env("small", set={"uavs.count": 0})
    g = SwarmSearchEnv("small")
    g.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\), expected \(4,\)"):
        g.step([0, 1])
    with pytest.raises(ValueError, match="unknown agent"):
        env.step({"uav_9": 0})
