"""The expert: the built-in planner's actions at each decision point, for imitation learning
and as a baseline. Flying them reproduces `swarmsearch run` with that planner, track for track;
here they are also collected as (observation, action) pairs, the data set of behaviour cloning.

    python python/examples/expert.py
"""

import numpy as np

import swarmsearch
from swarmsearch.env import SwarmSearchEnv

env = SwarmSearchEnv("paper", planner="aco_apf", record=True)
obs, info = env.reset(options={"world_seed": 7})  # the world of `swarmsearch run paper --seed 7`
maps, states, actions = [], [], []
ret = 0.0
while True:
    act = env.expert_actions()
    keep = info["controlled"]  # the agents whose action is flown
    maps.append(obs["map"][keep])
    states.append(obs["state"][keep])
    actions.append(act[keep])
    obs, reward, terminated, truncated, info = env.step(act)
    ret += reward
    if terminated or truncated:
        break

s = env.summary()
cli = swarmsearch.run("paper", seed=7)
print(f"expert: {s['steps']} steps, captured {s['captured']}, return {ret:.3f}")
print(f"swarmsearch.run('paper', seed=7): {cli['steps']} steps, captured {cli['captured']}")
assert np.array_equal(s["tracks"]["x"], cli["tracks"]["x"]), "the same mission"
X = np.concatenate(maps)
print(f"behaviour-cloning data: {X.shape[0]} decisions, maps {X.shape[1:]}, "
      f"action counts {np.bincount(np.concatenate(actions), minlength=8).tolist()}")
