"""Rank a planner written in Python against the built-in ones, on the same worlds and with the
same statistics as `swarmsearch batch` (paired by world: the mean difference with its 95%
interval and the Wilcoxon signed-rank p-value).

The heuristic: each UAV looks along each move its action mask allows and takes the one whose
ray through its observation crosses the most target probability not yet searched (a one-step
version of "fly towards the mass"), or a detected target, keeping its heading on ties.

    python python/examples/rank_heuristic.py            # 10 generated 300 x 300 worlds: seconds
    python python/examples/rank_heuristic.py paper 30   # the paper's own, 30 worlds: minutes

(The embedded `small` scenario lists its world, so all its "worlds" are the same one: the
default here is the paper's scenario shrunk, whose worlds are generated from their seeds.)
"""

import sys

import numpy as np

import swarmsearch
from swarmsearch.env import CHANNELS

LOG_P, SEARCHED, TARGETS = (CHANNELS.index(c) for c in ("log_p", "searched", "targets"))
MOVES = np.array(swarmsearch.MOVES)


class TowardsTheMass:
    """Per UAV, the allowed move whose ray through the crop sees the most unsearched P."""

    __name__ = "towards_the_mass"

    def __init__(self, obs_size=21):
        half = obs_size // 2
        steps = np.arange(1, half + 1)
        # Pixel (row, col) of each move's ray: row is map y, column map x (north-up crop).
        self.rows = half + MOVES[:, 1, None] * steps[None, :]
        self.cols = half + MOVES[:, 0, None] * steps[None, :]
        self.weight = 1.0 / steps  # nearer mass counts more
        self.last = {}

    def reset(self, env):
        self.last = {}

    def __call__(self, obs, env):
        actions = {}
        for agent, o in obs.items():
            mask = o["action_mask"]
            if not mask.any():  # not controlled: the action is ignored
                actions[agent] = 0
                continue
            p = np.exp(o["map"][LOG_P]) * (1.0 - o["map"][SEARCHED])
            # A detected target in the crop outweighs any probability mass: chase it.
            p = p + 100.0 * o["map"][TARGETS]
            score = (p[self.rows, self.cols] * self.weight).sum(axis=1)
            score = np.where(mask == 1, score, -np.inf)
            best = int(np.argmax(score))
            keep = self.last.get(agent)
            if keep is not None and mask[keep] and score[keep] >= score[best]:
                best = keep
            actions[agent] = self.last[agent] = best
        return actions


# The paper's scenario on a 300 x 300 map, with fewer targets and obstacles and a shorter flight.
SHRUNK = {"map.width": 300, "map.height": 300, "uavs.resource": 800.0, "world.targets": 5,
          "world.obstacles": 5}


def main():
    scenario = sys.argv[1] if len(sys.argv) > 1 else "paper"
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    ev = swarmsearch.evaluate(
        TowardsTheMass(), scenario, runs=runs, seeds=[101],
        set=SHRUNK if len(sys.argv) <= 1 else None,
        against=["mtpm", "mtpm+tour", "mtpm+greedy", "uniform+lawnmower", "uniform+random"],
    )
    for metric in ("captured", "coverage"):
        print(ev.table(metric))
        print()
    runs = ev.runs  # a pandas DataFrame when pandas is installed, else a list of dicts
    print(type(runs).__name__, "of", len(runs), "runs")


if __name__ == "__main__":
    main()
