"""CPU time per world-step of the vectorised env on one thread (``threads=1``): one world
stepped over and over against sixteen in turn, with the default observation and a 5 x 5 one,
and with the paper's sensor radius (50) and a small one (10). Separates what the caches save a
single env (docs/PERFORMANCE.md, "The Python environments").

    python python/bench/world_step_cpu.py
"""

import time

import numpy as np

from swarmsearch import _native
from swarmsearch.env import _native_args, _weights

WEIGHTS = _weights(None)


def cpu_per_world_step(sets: dict, worlds: int, steps: int, obs_size: int = 21) -> float:
    """Microseconds of CPU per world-step, from step 300 of each mission, random actions."""
    path, text, args = _native_args("paper", sets, None)
    env = _native.VecEnv(path, text, args, worlds, None, None, obs_size, 210.0, -30.0,
                         WEIGHTS, False, 1, 1)
    env.reset(1)
    # Fresh random actions every step (one fixed action flies every UAV straight to the edge,
    # where half its disc is off the map), drawn before the clock starts.
    rng = np.random.default_rng(0)
    for _ in range(300):
        env.step(rng.integers(0, 8, worlds * 4))
    actions = [rng.integers(0, 8, worlds * 4) for _ in range(steps)]
    start = time.process_time()
    for a in actions:
        env.step(a)
    return (time.process_time() - start) / (steps * worlds) * 1e6


def main():
    for name, sets in [("R_uav = 50 (the paper)", {}), ("R_uav = 10", {"sensing.r_uav": 10.0})]:
        one = cpu_per_world_step(sets, 1, 2000)
        many = cpu_per_world_step(sets, 16, 150)
        small = cpu_per_world_step(sets, 16, 150, obs_size=5)
        print(f"1000 x 1000, {name}: one world {one:.1f} us, 16 worlds {many:.1f} us, "
              f"16 worlds with obs_size=5 {small:.1f} us of CPU per world-step")


if __name__ == "__main__":
    main()
