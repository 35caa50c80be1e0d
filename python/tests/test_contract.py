"""The environments' contract (issue 27, items 1-5): no leak through the spaces, actions
outside the action space refused, shapes checked, threads capped, and the conventions every
env shares (reset before step, close, seeds and options checked, Gymnasium ids, the state, the
masks, the vector env's info)."""

import gc
import os
import signal
import threading
import warnings
import weakref

import gymnasium
import numpy as np
import pytest

import swarmsearch
from swarmsearch.env import (
    OUTCOME,
    PROGRESS,
    STATE,
    EnvClosed,
    ResetNeeded,
    SwarmSearchEnv,
    SwarmSearchVectorEnv,
    choose_threads,
    parallel_env,
)

# --- 1. the spaces keep no env alive -----------------------------------------------------


def test_envs_are_freed_after_their_spaces_were_asked_for():
    refs = []
    for _ in range(50):
        env = parallel_env("small", obs_size=5, view=20)
        for a in env.possible_agents:
            assert env.observation_space(a) is env.observation_space(a)
            env.action_space(a)
        refs.append(weakref.ref(env))
        del env
    gc.collect()
    alive = sum(r() is not None for r in refs)
    assert alive == 0, f"{alive} of 50 envs still alive"


# --- 2. actions outside the action space ---------------------------------------------------

BAD = [8, -1, 9, {}, 2.7, "3", float("nan"), None, True, np.float32(1.0), [1]]


@pytest.mark.parametrize("bad", BAD, ids=repr)
def test_the_parallel_env_refuses_an_action_outside_discrete_8(bad):
    env = parallel_env("small", obs_size=5, view=20)
    env.reset(seed=1)
    acts = {a: 0 for a in env.agents}
    acts["uav_2"] = bad
    with pytest.raises(ValueError, match="uav_2") as e:
        env.step(acts)
    assert repr(bad) in str(e.value) or str(bad) in str(e.value)
    # Nothing was flown: the env is still at its first decision point and steps on.
    k = env.step_index
    env.step({a: 0 for a in env.agents})
    assert env.step_index == k + 1


def test_numpy_integers_are_actions():
    env = parallel_env("small", obs_size=5, view=20)
    env.reset(seed=1)
    _, _, _, _, info = env.step({a: np.int64(i) for i, a in enumerate(env.agents)})
    env.step({a: np.array(3, dtype=np.int32) for a in env.agents})


@pytest.mark.parametrize(
    "bad,shown", [(8, "8"), (-1, "-1"), (2.7, "2.7"), ("3", "'3'"), (float("nan"), "nan"), ({}, "{}")]
)
def test_the_centralised_envs_refuse_an_action_outside_the_space(bad, shown):
    env = SwarmSearchEnv("small", obs_size=5, view=20)
    env.reset(seed=1)
    acts = [0, 0, bad, 0]
    with pytest.raises(ValueError, match="uav_2") as e:
        env.step(np.array(acts, dtype=object) if isinstance(bad, (dict, str)) else acts)
    assert shown in str(e.value)
    venv = SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1)
    venv.reset(seed=1)
    acts = [[0, 0, 0, 0], [0, 0, bad, 0]]
    with pytest.raises(ValueError, match="env 1, uav_2") as e:
        venv.step(np.array(acts, dtype=object) if isinstance(bad, (dict, str)) else acts)
    assert shown in str(e.value)


def test_an_action_for_a_terminated_agent_is_refused():
    env = parallel_env("small", obs_size=5, view=20, set={"uavs.resource": 120.0})
    env.reset(seed=1)
    while len(env.agents) == len(env.possible_agents):
        env.step(env.expert_actions())
    gone = next(a for a in env.possible_agents if a not in env.agents)
    acts = env.expert_actions()
    acts[gone] = 0
    with pytest.raises(ValueError, match=f"action for {gone}: the agent has terminated"):
        env.step(acts)
    with pytest.raises(ValueError, match="unknown agent 'uav_9'"):
        env.step({"uav_9": 0})


# --- 3. shapes ------------------------------------------------------------------------------


def test_shapes_are_checked():
    env = SwarmSearchEnv("small", obs_size=5, view=20)
    env.reset(seed=1)
    for shape in [(4, 1), (1, 4), (2,), (5,), ()]:
        with pytest.raises(ValueError, match=r"expected \(4,\)"):
            env.step(np.zeros(shape, dtype=np.int64))
    venv = SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1)
    venv.reset(seed=1)
    for shape in [(4, 2), (8,), (2, 4, 1), (1, 4)]:
        with pytest.raises(ValueError, match=r"expected \(2, 4\)"):
            venv.step(np.zeros(shape, dtype=np.int64))
    venv.step(np.zeros((2, 4), dtype=np.int64))


# --- 4. threads -----------------------------------------------------------------------------


def test_threads_are_checked_and_capped():
    cores = len(os.sched_getaffinity(0))
    for bad in (-1, 0):
        with pytest.raises(ValueError, match="threads"):
            SwarmSearchVectorEnv(2, "small", threads=bad)
    with pytest.raises(TypeError, match="threads"):
        SwarmSearchVectorEnv(2, "small", threads=1.5)
    with pytest.warns(UserWarning, match="threads=1000: more than can help"):
        venv = SwarmSearchVectorEnv(3, "small", obs_size=5, view=20, threads=1000)
    assert venv.threads == min(3, cores)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert choose_threads(1, 3) == 1
        assert choose_threads(None, 1) == 1
        assert 1 <= choose_threads(None, 64) <= cores


def test_the_default_thread_count_leaves_busy_cores_alone(monkeypatch):
    import swarmsearch.env as E

    monkeypatch.setattr(E, "_usable_cores", lambda: 2)
    for load, envs, want in [(0.0, 16, 2), (0.3, 16, 2), (1.0, 16, 1), (7.5, 16, 1), (0.0, 1, 1)]:
        monkeypatch.setattr(E, "_busy_cores", lambda: load)
        assert choose_threads(None, envs) == want, (load, envs)
    monkeypatch.setattr(E, "_usable_cores", lambda: 8)
    monkeypatch.setattr(E, "_busy_cores", lambda: 2.6)
    assert choose_threads(None, 16) == 5 and choose_threads(None, 3) == 3
    # An explicit count is kept (up to the cap) whatever the load.
    assert choose_threads(2, 16) == 2


# --- 5. conventions -------------------------------------------------------------------------


@pytest.mark.parametrize("make", [
    lambda: parallel_env("small", obs_size=5, view=20),
    lambda: SwarmSearchEnv("small", obs_size=5, view=20),
    lambda: SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1),
], ids=["parallel", "gymnasium", "vector"])
def test_step_before_reset_raises_everywhere(make):
    env = make()
    acts = ({a: 0 for a in env.possible_agents} if hasattr(env, "possible_agents")
            else np.zeros(env.action_space.shape, dtype=np.int64))
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(acts)
    assert issubclass(ResetNeeded, RuntimeError)
    assert isinstance(env.metadata["render_fps"], int)


def test_a_finished_episode_needs_a_reset():
    env = SwarmSearchEnv("small", obs_size=5, view=20, max_steps=5)
    env.reset(seed=1)
    for _ in range(5):
        *_, term, trunc, _ = env.step(env.expert_actions())
    assert trunc
    with pytest.raises(ResetNeeded, match="episode ended"):
        env.step(env.expert_actions())
    env.reset()
    env.step(env.expert_actions())


def test_gymnasium_ids_are_registered():
    env = gymnasium.make("swarmsearch/SwarmSearch-v0", scenario="small", obs_size=5, view=20,
                         max_steps=20)
    obs, info = env.reset(seed=3)
    assert info["world_seed"] == swarmsearch.world_seed(3, 0)
    env.step(env.action_space.sample())
    venv = gymnasium.make_vec("swarmsearch/SwarmSearch-v0", num_envs=2, scenario="small",
                              obs_size=5, view=20, threads=1)
    assert isinstance(venv, SwarmSearchVectorEnv) and venv.num_envs == 2
    obs, info = venv.reset(seed=3)
    assert obs["map"].shape[:2] == (2, 4)


def test_the_state_is_compact_and_in_its_space():
    env = parallel_env("small", obs_size=5, view=20)
    obs, _ = env.reset(seed=2)
    s = env.state()
    n = len(env.possible_agents)
    assert s.shape == env.state_space.shape == (n * len(STATE) + len(PROGRESS),)
    assert env.state_space.contains(s)
    assert np.array_equal(s[: n * len(STATE)], np.concatenate([obs[a]["state"] for a in env.possible_agents]))
    for _ in range(30):
        obs, *_ = env.step(env.expert_actions())
    s = env.state()
    assert env.state_space.contains(s)
    coverage, _, searched, time = s[-4:]
    assert 0 < coverage < 1 and 0 < searched < 1
    assert time == pytest.approx(env.step_index / env.max_steps)


def test_action_masks_for_masked_ppo():
    env = SwarmSearchEnv("small", obs_size=5, view=20)
    obs, info = env.reset(seed=1)
    m = env.action_masks()
    assert m.dtype == bool and m.shape == (4 * 8,)
    for i in range(4):
        row, seen = m[i * 8:(i + 1) * 8], obs["action_mask"][i]
        if info["controlled"][i]:
            assert np.array_equal(row, seen.astype(bool))
        else:
            assert not seen.any() and row.all()
    # A UAV not controlled (here: landed) has an empty observed mask; masked PPO gets all True.
    env = SwarmSearchEnv("small", obs_size=5, view=20, set={"uavs.resource": 120.0})
    obs, info = env.reset(seed=1)
    while info["controlled"].all():
        obs, _, _, _, info = env.step(env.expert_actions())
    i = int(np.flatnonzero(~info["controlled"])[0])
    assert not obs["action_mask"][i].any() and env.action_masks()[i * 8:(i + 1) * 8].all()
    p = parallel_env("small", obs_size=5, view=20)
    pobs, _ = p.reset(seed=1)
    assert set(p.action_masks()) == set(p.agents)


def test_vector_info_has_masks_and_the_episode_outcome():
    venv = SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1, max_steps=25)
    single = SwarmSearchEnv("small", obs_size=5, view=20, max_steps=25)
    venv.reset(seed=4, options={"world": 3})
    single.reset(seed=4, options={"world": 4})
    total = 0.0
    for k in range(25):
        acts = venv.expert_actions()
        _, r, term, trunc, info = venv.step(acts)
        _, sr, *_ = single.step(acts[1])
        total += sr
        for key in ("illegal", "agent_rewards", "was_reset", "world_seed"):
            assert info[f"_{key}"].all()
        if k < 24:
            assert "captured" not in info and "episode_return" not in info
    assert trunc.all()
    assert info["world_seed"].tolist() == [swarmsearch.world_seed(4, 3), swarmsearch.world_seed(4, 4)]
    for key in OUTCOME:
        assert info[f"_{key}"].all()
    s = single.summary()
    assert info["captured"][1] == s["captured"] and info["targets"][1] == s["targets"]
    assert info["coverage"][1] == s["coverage"] and info["episode_steps"][1] == s["steps"] == 25
    assert info["_episode_return"].all()
    assert info["episode_return"][1] == pytest.approx(total, rel=1e-5)
    # The next step resets both (next-step autoreset) onto the batch's next worlds: 5 and 6.
    _, r, _, _, info = venv.step(venv.expert_actions())
    assert info["was_reset"].all() and "_episode_return" not in info
    assert info["world_seed"].tolist() == [swarmsearch.world_seed(4, 5), swarmsearch.world_seed(4, 6)]


def test_gymnasiums_episode_statistics_wrap_the_vector_env():
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    venv = RecordEpisodeStatistics(
        SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1, max_steps=10))
    venv.reset(seed=1)
    for _ in range(10):
        _, _, _, trunc, info = venv.step(venv.unwrapped.expert_actions())
    assert trunc.all() and info["_episode"].all()
    assert info["episode"]["l"].tolist() == [10, 10]
    assert info["episode"]["r"] == pytest.approx(info["episode_return"])


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


@pytest.mark.skipif(not os.path.isdir("/proc/self/task") or len(os.sched_getaffinity(0)) < 2,
                    reason="counts the process's threads (Linux, 2 cores)")
def test_close_releases_the_threads_and_refuses_later_calls():
    before = _threads()
    venv = SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=2)
    venv.reset(seed=1)
    venv.step(venv.expert_actions())
    assert _threads() > before
    venv.close()
    # The spinning helper is joined at once; rayon's builders exit as their pool is dropped.
    for _ in range(2000):
        if _threads() <= before:
            break
        threading.Event().wait(0.005)
    assert _threads() <= before
    with pytest.raises(EnvClosed):
        venv.step(np.zeros((2, 4), dtype=np.int64))
    with pytest.raises(EnvClosed):
        venv.reset(seed=1)
    venv.close()  # twice is fine
    for env in (parallel_env("small", obs_size=5, view=20), SwarmSearchEnv("small", obs_size=5, view=20)):
        env.reset(seed=1)
        env.close()
        with pytest.raises(EnvClosed):
            env.reset(seed=1)
        with pytest.raises(EnvClosed):
            env.world_seed


def test_negative_integers_name_the_argument():
    env = SwarmSearchEnv("small", obs_size=5, view=20)
    with pytest.raises(ValueError, match="seed: -1"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match=r"options\['world'\]: -1"):
        env.reset(options={"world": -1})
    with pytest.raises(ValueError, match=r"options\['world_seed'\]: -2"):
        env.reset(options={"world_seed": -2})
    with pytest.raises(ValueError, match="num_envs: -1"):
        SwarmSearchVectorEnv(-1, "small")
    with pytest.raises(ValueError, match="runs: -1"):
        swarmsearch.batch("small", runs=-1)
    with pytest.raises(ValueError, match="seed: -1"):
        swarmsearch.run("small", seed=-1)
    with pytest.raises(ValueError, match="seed: -1"):
        swarmsearch.batch("small", runs=1, seed=[3, -1])
    with pytest.raises(ValueError, match="max_steps: 0"):
        SwarmSearchEnv("small", max_steps=0)
    with pytest.raises(ValueError, match="seed: .* too large"):
        parallel_env("small", seed=2**64)


def test_reset_options_are_checked_and_the_vector_env_honours_them():
    env = SwarmSearchEnv("small", obs_size=5, view=20)
    with pytest.raises(ValueError, match="unknown key 'wrld'"):
        env.reset(options={"wrld": 1})
    with pytest.raises(TypeError, match="options: expected a dict"):
        env.reset(options=[("world", 1)])
    with pytest.raises(ValueError, match="not both"):
        env.reset(options={"world": 1, "world_seed": 5})
    p = parallel_env("small", obs_size=5, view=20)
    with pytest.warns(UserWarning, match="unknown key 'wrld'"):
        p.reset(options={"wrld": 1})
    with pytest.raises(TypeError, match="options: expected a dict"):
        p.reset(options=3)
    venv = SwarmSearchVectorEnv(2, "small", obs_size=5, view=20, threads=1)
    _, info = venv.reset(seed=6, options={"world": 7})
    assert info["world_seed"].tolist() == [swarmsearch.world_seed(6, 7), swarmsearch.world_seed(6, 8)]
    with pytest.raises(ValueError, match="unknown key 'world_seed'"):
        venv.reset(options={"world_seed": 3})


def test_the_name_lists_are_what_the_messages_list():
    assert "uniform" in swarmsearch.METHODS and "external" in swarmsearch.PLANNERS
    with pytest.raises(ValueError) as e:
        swarmsearch.run("small", method="nope")
    for m in swarmsearch.METHODS:
        assert m in str(e.value)
    with pytest.raises(ValueError) as e:
        swarmsearch.run("small", planner="nope")
    for p in swarmsearch.PLANNERS:
        assert p in str(e.value)


def test_the_package_is_typed():
    pkg = os.path.dirname(swarmsearch.__file__)
    assert os.path.exists(os.path.join(pkg, "py.typed"))
    stub = open(os.path.join(pkg, "_native.pyi")).read()
    for name in ("def batch", "def summarise_rows", "class Env", "def fork", "class VecEnv"):
        assert name in stub


def test_ctrl_c_stops_a_batch():
    # SIGINT arrives while the batch runs; the batch polls the signal handlers and raises what
    # the handler raised. Uninterrupted, the batch would fly 40,000 paper missions on one
    # thread (hours): if Ctrl-C did not stop it, the KeyboardInterrupt would come only after
    # that, and the test would not end.
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            swarmsearch.batch("paper", methods=["mtpm", "tpm"], runs=20000, seed=1, jobs=1)
    finally:
        timer.cancel()


def test_a_policy_flown_mission_is_not_labelled_as_the_built_in_planner():
    env = parallel_env("small", obs_size=5, view=20, max_steps=30)
    env.reset(seed=1)
    while env.agents:
        env.step(env.expert_actions())
    s = env.summary()
    assert (s["planner"], s["method"], s["prior"]) == ("external", "mtpm+external", "mtpm")
    assert env.summary(planner="mine")["method"] == "mtpm+mine"
    assert env.summary(planner=None)["planner"] == "aco_apf"
