"""Environment throughput: swarmsearch's single (Gymnasium), parallel (PettingZoo) and
vectorised envs against DSSE (the Drone Swarm Search environment, PettingZoo, from PyPI), all
stepped with uniform random actions (0-7 for ours, 0-8 for DSSE's nine) on 40 x 40, 200 x 200
and 1000 x 1000 grids with 4 UAVs, one after another in the same process.

    pip install ./python dsse
    python python/bench/bench_envs.py [--seconds 10] [--write-doc docs/PERFORMANCE.md]

env-steps/s counts calls of ``step`` per second times the worlds each steps (1, or N for the
vectorised env and for Gymnasium's SyncVectorEnv of N single envs); agent-steps/s multiplies
by the 4 UAVs. Episodes reset when they end (resets included in the time): ours when the
mission ends, DSSE's at its timestep_limit (200) or when every person is found. Each
measurement starts after every world has finished one episode. Our observation is the default
one (6 x 21 x 21 crop per agent, state and action mask), computed every step. The last column,
agent-steps per CPU-second of the process, tells how much of a figure is the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import sys
import time

import numpy as np

GRIDS = (40, 200, 1000)
UAVS = 4


def scenario(grid: int) -> tuple[str, dict]:
    """The paper's scenario at 1000 x 1000; scaled-down worlds on the smaller grids."""
    if grid >= 1000:
        return "paper", {}
    if grid == 200:
        return "paper", {
            "name": "bench200", "map.width": 200, "map.height": 200, "sensing.r_uav": 10.0,
            "sensing.r_atk": 2.0, "uavs.r_safe": 2.0, "uavs.r_rep": 4.0, "uavs.resource": 600.0,
            "world.targets": 10, "world.obstacles": 8, "world.target_radius": [4.0, 10.0],
            "world.obstacle_radius": [4.0, 10.0], "world.target_speed": [0.2, 0.4],
        }
    return "paper", {
        "name": "bench40", "map.width": 40, "map.height": 40, "sensing.r_uav": 3.0,
        "sensing.r_atk": 1.5, "uavs.r_safe": 1.0, "uavs.r_rep": 2.0, "uavs.resource": 200.0,
        "uavs.takeoff_interval": 2, "uavs.e_reserve": 3.0, "world.targets": 4,
        "world.obstacles": 2, "world.target_radius": [2.0, 5.0],
        "world.obstacle_radius": [1.5, 3.0], "world.target_speed": [0.1, 0.3],
    }


def timed(step, seconds: float, warm) -> tuple[int, float, float]:
    """Call ``step()`` (which returns how many env-steps it made) until ``warm()`` says every
    world has finished an episode (so that the timing is of missions in their steady state,
    resets and the first touches of new worlds' maps included at their rate), then for about
    ``seconds``. Returns (env-steps, wall seconds, CPU seconds of the process)."""
    while not warm():
        step()
    n, start, cpu = 0, time.perf_counter(), time.process_time()
    while True:
        for _ in range(16):
            n += step()
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return n, elapsed, time.process_time() - cpu


def rates(n: int, wall: float, cpu: float) -> tuple[float, float]:
    """(env-steps per wall second, env-steps per CPU second)."""
    return n / wall, n / cpu


def ours_parallel(grid: int, seconds: float) -> float:
    from swarmsearch.env import parallel_env

    s, sets = scenario(grid)
    env = parallel_env(s, set=sets)
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    episodes = [0]

    def step():
        if not env.agents:
            env.reset()
            episodes[0] += 1
        acts = rng.integers(0, 8, len(env.agents))
        env.step(dict(zip(env.agents, acts.tolist())))
        return 1

    return rates(*timed(step, seconds, lambda: episodes[0] > 0))


def ours_single(grid: int, seconds: float) -> float:
    from swarmsearch.env import SwarmSearchEnv

    s, sets = scenario(grid)
    env = SwarmSearchEnv(s, set=sets)
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    episodes = [0]

    def step():
        _, _, term, trunc, _ = env.step(rng.integers(0, 8, UAVS))
        if term or trunc:
            env.reset()
            episodes[0] += 1
        return 1

    return rates(*timed(step, seconds, lambda: episodes[0] > 0))


def ours_vector(grid: int, seconds: float, num_envs: int, threads: int) -> float:
    from swarmsearch.env import SwarmSearchVectorEnv

    s, sets = scenario(grid)
    env = SwarmSearchVectorEnv(num_envs=num_envs, scenario=s, set=sets, threads=threads)
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    reset = np.zeros(num_envs, dtype=bool)

    def step():
        info = env.step(rng.integers(0, 8, (num_envs, UAVS)))[4]
        reset[:] |= info["was_reset"]
        return num_envs

    return rates(*timed(step, seconds, lambda: reset.all()))


def ours_sync(grid: int, seconds: float, num_envs: int) -> tuple[float, float]:
    """The same worlds as the vectorised env, as single envs in Gymnasium's SyncVectorEnv
    (what a user would otherwise step): one thread, the worlds in turn from Python."""
    import gymnasium
    from swarmsearch.env import SwarmSearchEnv

    s, sets = scenario(grid)
    env = gymnasium.vector.SyncVectorEnv(
        [lambda: SwarmSearchEnv(s, set=sets) for _ in range(num_envs)])
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    done = np.zeros(num_envs, dtype=bool)

    def step():
        _, _, term, trunc, _ = env.step(rng.integers(0, 8, (num_envs, UAVS)))
        done[:] |= term | trunc
        return num_envs

    return rates(*timed(step, seconds, lambda: done.all()))


def dsse(grid: int, seconds: float) -> float:
    from DSSE import DroneSwarmSearch

    env = DroneSwarmSearch(
        grid_size=grid, drone_amount=UAVS, person_amount=UAVS, timestep_limit=200,
        render_mode="ansi", render_grid=False, render_gradient=False,
    )
    rng = np.random.default_rng(0)
    corners = [(0, 0), (grid - 1, 0), (0, grid - 1), (grid - 1, grid - 1)]
    options = {"drones_positions": corners[:UAVS]}
    env.reset(options=options)
    episodes = [0]

    def step():
        if not env.agents:
            env.reset(options=options)
            episodes[0] += 1
        acts = rng.integers(0, 9, len(env.agents))
        env.step(dict(zip(env.agents, acts.tolist())))
        return 1

    return rates(*timed(step, seconds, lambda: episodes[0] > 0))


def measure(seconds: float, num_envs: int, threads: int) -> dict:
    out = {}
    for g in GRIDS:
        row = {
            "DSSE": dsse(g, seconds),
            "parallel": ours_parallel(g, seconds),
            "single": ours_single(g, seconds),
            f"vectorised ({num_envs} worlds, {threads} threads)": ours_vector(
                g, seconds, num_envs, threads),
            f"{num_envs} single envs in Gymnasium's SyncVectorEnv": ours_sync(g, seconds, num_envs),
        }
        out[g] = row
        print(f"{g:>5} x {g:<5}: " + ", ".join(f"{k} {v[0]:,.0f}" for k, v in row.items())
              + " env-steps/s", flush=True)
    return out


def table(res: dict) -> str:
    lines = [
        "| grid | environment | env-steps/s | agent-steps/s | x DSSE | agent-steps per CPU-second |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    ratios = []
    for g, row in res.items():
        dsse_rate = row["DSSE"][0]
        for name, (rate, per_cpu) in row.items():
            x = "1" if name == "DSSE" else f"**{rate / dsse_rate:,.1f}x**"
            lines.append(f"| {g} x {g} | {name} | {rate:,.0f} | {UAVS * rate:,.0f} | {x} | "
                         f"{UAVS * per_cpu:,.0f} |")
        vec = next(v for k, v in row.items() if k.startswith("vectorised"))
        sync = next(v for k, v in row.items() if "SyncVectorEnv" in k)
        ratios.append(f"{g} x {g}: **{vec[0] / row['single'][0]:.2f}x** the single env, "
                      f"{vec[0] / sync[0]:.2f}x the SyncVectorEnv")
    lines.append("")
    lines.append("Vectorised env, agent-steps/s: " + "; ".join(ratios) + ".")
    return "\n".join(lines)


def write_doc(path: str, text: str) -> None:
    start, end = "<!-- python-bench:start -->", "<!-- python-bench:end -->"
    doc = open(path).read()
    block = f"{start}\n{text}\n{end}"
    if start in doc:
        doc = re.sub(re.escape(start) + ".*?" + re.escape(end), lambda _: block, doc, flags=re.S)
    else:
        doc = doc.rstrip("\n") + "\n\n" + block + "\n"
    tmp = path + ".tmp"
    open(tmp, "w").write(doc)
    os.replace(tmp, path)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=10.0, help="time per measurement (after a warm-up)")
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json", help="also write the figures as JSON")
    ap.add_argument("--write-doc", help="replace the marked block of this Markdown file")
    a = ap.parse_args()
    res = measure(a.seconds, a.num_envs, a.threads)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    text = table(res)
    text = (
        f"Uniform random actions, 4 UAVs; "
        f"{a.seconds:g} s per cell after a warm-up of one episode per world, measured one "
        f"after another in one process "
        f"(`python python/bench/bench_envs.py`), Python {platform.python_version()}, "
        f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d')}, load average {load:.1f} when it "
        f"ended.\n\n" + text
    )
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({str(k): v for k, v in res.items()}, f, indent=2)
    if a.write_doc:
        write_doc(a.write_doc, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
