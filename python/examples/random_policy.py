"""A random policy in the PettingZoo environment: each agent draws uniformly among the moves its
action mask allows. Compare it with the built-in planner on the same world.

    python python/examples/random_policy.py
"""

import numpy as np

import swarmsearch
from swarmsearch.env import parallel_env

env = parallel_env("small", record=True)
obs, infos = env.reset(seed=7)  # world 0 of `swarmsearch batch small --seed 7`
rng = np.random.default_rng(0)
total = dict.fromkeys(env.possible_agents, 0.0)
while env.agents:
    actions = {}
    for agent in env.agents:
        allowed = np.flatnonzero(obs[agent]["action_mask"])
        # Agents not controlled (waiting, or flown home by the core) have an empty mask.
        actions[agent] = int(rng.choice(allowed)) if allowed.size else 0
    obs, rewards, terminations, truncations, infos = env.step(actions)
    for agent, r in rewards.items():
        total[agent] += r

s = env.summary()
print(f"random policy on world seed {env.world_seed}: {s['steps']} steps, captured "
      f"{s['captured']}/{s['targets']}, coverage {100 * s['coverage']:.1f}%, "
      f"overridden moves {100 * s['overridden_share']:.1f}%")
print("returns:", {a: round(v, 3) for a, v in total.items()})
paper = swarmsearch.run("small", seed=env.world_seed)
print(f"the paper's planner on the same world: captured {paper['captured']}/{paper['targets']}, "
      f"coverage {100 * paper['coverage']:.1f}%")
