"""A few minutes of PPO (stable-baselines3) on the centralised Gymnasium environment, with its
learning curve as a PNG, and the trained policy against a random one and the built-in planners
on worlds it never trained on.

    pip install stable-baselines3 matplotlib      # torch comes with stable-baselines3
    python python/examples/train_ppo.py [--minutes 4] [--out python/examples/ppo_learning_curve.png]

The task: the `small` scenario (200 x 200 cells, 4 UAVs, 3 targets) with a coarse observation
(9 x 9 pixels over 90 cells), the default reward (captures plus probability mass searched,
minus forbidden moves and losses). The policy turns rather than picks one of the eight cells
(`TurnActions`: left 45 degrees, straight on, right 45 degrees, the turn limit phi_max of
eq. (2) as the action space), a common choice for fixed-wing UAVs. Training worlds come from
batch seed 1000, the evaluation from batch seed 7 (`swarmsearch batch small --seed 7` flies the
same worlds).
"""

import argparse
import time

import gymnasium
import numpy as np

import swarmsearch
from swarmsearch.env import SwarmSearchEnv

SCENARIO = "small"
SETTINGS = dict(obs_size=9, view=90.0)
EVAL_SEED, EVAL_WORLDS = 7, 10
ANGLES = np.arctan2([m[1] for m in swarmsearch.MOVES], [m[0] for m in swarmsearch.MOVES])


class TurnActions(gymnasium.Wrapper):
    """Each UAV's action relative to its heading: 0 turns left 45 degrees, 1 flies straight on,
    2 turns right 45 degrees (mapped to the neighbour move in that direction)."""

    def __init__(self, env):
        super().__init__(env)
        self.action_space = gymnasium.spaces.MultiDiscrete(np.full(env.n_agents, 3))

    def moves(self, action):
        st = self._obs["state"]
        want = np.arctan2(st[:, 2], st[:, 1]) + (1 - np.asarray(action)) * (np.pi / 4)
        diff = np.angle(np.exp(1j * (ANGLES[None, :] - want[:, None])))
        return np.argmin(np.abs(diff), axis=1)

    def reset(self, **kwargs):
        self._obs, info = self.env.reset(**kwargs)
        return self._obs, info

    def step(self, action):
        self._obs, *rest = self.env.step(self.moves(action))
        return (self._obs, *rest)


def make(seed):
    def thunk():
        from stable_baselines3.common.monitor import Monitor

        return Monitor(TurnActions(SwarmSearchEnv(SCENARIO, seed=seed, **SETTINGS)))

    return thunk


def evaluate(policy, label):
    """Mean return and captures over the evaluation worlds (world i of batch seed EVAL_SEED)."""
    env = TurnActions(SwarmSearchEnv(SCENARIO, record=True, **SETTINGS))
    returns, captured = [], []
    rng = np.random.default_rng(0)
    for i in range(EVAL_WORLDS):
        obs, info = env.reset(seed=EVAL_SEED, options={"world": i})
        ret, done = 0.0, False
        while not done:
            act = policy(env, obs, rng)
            obs, r, term, trunc, info = env.step(act)
            ret += r
            done = term or trunc
        returns.append(ret)
        captured.append(env.unwrapped.summary()["captured"])
    print(f"{label:>28}: return {np.mean(returns):6.3f}, captured {np.mean(captured):.2f} "
          f"(mean of {EVAL_WORLDS} unseen worlds)")
    return float(np.mean(returns)), float(np.mean(captured))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=4.0, help="training time budget")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--out", default="python/examples/ppo_learning_curve.png")
    a = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch.set_num_threads(1)
    venv = DummyVecEnv([make(1000 + i) for i in range(a.envs)])

    class Budget(BaseCallback):
        """Stops at the time budget; records each finished episode's return."""

        def __init__(self, seconds):
            super().__init__()
            self.seconds, self.curve = seconds, []

        def _on_training_start(self):
            self.start = time.perf_counter()

        def _on_step(self):
            for info in self.locals["infos"]:
                if "episode" in info:
                    self.curve.append((self.num_timesteps, info["episode"]["r"]))
            return time.perf_counter() - self.start < self.seconds

    model = PPO("MultiInputPolicy", venv, n_steps=256, batch_size=512, learning_rate=3e-4,
                ent_coef=0.01, gamma=0.995, policy_kwargs=dict(net_arch=[128, 128]), seed=0,
                verbose=0)
    budget = Budget(a.minutes * 60)
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**9, callback=budget)
    took = time.perf_counter() - t0
    print(f"trained {model.num_timesteps} steps ({len(budget.curve)} episodes) in {took:.0f} s")

    def ppo(env, obs, rng):
        act, _ = model.predict(obs, deterministic=False)
        return act

    def uniform(env, obs, rng):
        return rng.integers(0, 3, env.unwrapped.n_agents)

    def expert(env, obs, rng):
        # The planner's moves, as turns (its moves are within the turn limit).
        moves = env.unwrapped.expert_actions()
        heading = np.arctan2(obs["state"][:, 2], obs["state"][:, 1])
        turn = np.angle(np.exp(1j * (ANGLES[moves] - heading)))
        return np.clip(1 - np.round(turn / (np.pi / 4)), 0, 2).astype(int)

    scores = {
        "random": evaluate(uniform, "random turns"),
        "ppo": evaluate(ppo, "PPO"),
        "expert": evaluate(expert, "built-in planner (aco_apf)"),
    }
    batch = swarmsearch.batch(SCENARIO, methods=["mtpm", "mtpm+random"], runs=EVAL_WORLDS,
                              seed=EVAL_SEED)
    for m in ["mtpm", "mtpm+random"]:
        print(f"{'swarmsearch.batch ' + m:>28}: captured {batch.method(m)['captured'].mean():.2f}")

    steps = np.array([s for s, _ in budget.curve])
    rets = np.array([r for _, r in budget.curve])
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    ax.plot(steps, rets, ".", alpha=0.25, color="#0072B2", label="training episode")
    if len(rets) >= 20:
        w = max(len(rets) // 20, 5)
        smooth = np.convolve(rets, np.ones(w) / w, mode="valid")
        ax.plot(steps[w - 1:], smooth, color="#0072B2", lw=2, label=f"mean of {w}")
    for key, colour, name in [("random", "#999999", "random turns"),
                              ("expert", "#D55E00", "built-in planner (aco_apf)"),
                              ("ppo", "#009E73", "PPO, final")]:
        ax.axhline(scores[key][0], color=colour, ls="--", lw=1.2,
                   label=f"{name}: {scores[key][0]:.2f} on unseen worlds")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("episode return (team)")
    ax.set_title(f"PPO on swarmsearch '{SCENARIO}' ({took / 60:.1f} min, {a.envs} envs)")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
