"""Stable-Baselines3's PPO on the SBL arena, with nothing of the user's between them.

Usage (needs the ``rl`` extra: ``pip install -e ".[rl]"``)::

    python examples/sb3_ppo_arena.py [--steps 20000] [--envs 4]

The arena's observation is a ``Dict`` of percepts; ``FlattenObservation`` makes it one vector.
Its ``info["scene"]`` (a :class:`sbl.Scene`) pickles and deep-copies, so SB3's environment
checker, ``DummyVecEnv`` (which deep-copies infos) and ``SubprocVecEnv`` (which pickles them
between processes) all take the arena as it is. The script prints SB3's checker verdict, a few
steps of both vector envs, and the mean episode length of a random policy and of PPO after
``--steps`` steps of training, on the same evaluation seeds (``sbl/Arena-v0`` cuts episodes at
300 steps: 300 means the platform was not reached). It shows the plumbing, not a tuned agent:
20,000 steps are too few for PPO to find the hidden platform from the arena's start.
"""

from __future__ import annotations

import argparse
import statistics
from typing import Any

import gymnasium as gym
from gymnasium.wrappers import FlattenObservation
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import sbl  # registers sbl/Arena-v0

# The arena's hidden platform, and starts away from it.
CONFIG = {"platform": {"x": 1.5, "y": 1.5, "radius": 0.25}}


def make_arena() -> gym.Env[Any, Any]:
    return FlattenObservation(gym.make("sbl/Arena-v0", config=CONFIG))


def episode_lengths(model: PPO | None, seeds: range) -> list[int]:
    env = make_arena()
    lengths = []
    for seed in seeds:
        observation, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        steps, done = 0, False
        while not done:
            if model is None:
                action = env.action_space.sample()
            else:
                action, _ = model.predict(observation, deterministic=True)
            observation, _, terminated, truncated, _ = env.step(action)
            steps, done = steps + 1, terminated or truncated
        lengths.append(steps)
    return lengths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--envs", type=int, default=4)
    args = parser.parse_args()
    print(f"sbl {sbl.__version__}: SB3 check_env on FlattenObservation(sbl/Arena-v0) ...")
    check_env(make_arena())  # raises on any problem
    print("  passed")
    for kind in (DummyVecEnv, SubprocVecEnv):
        vec = make_vec_env(make_arena, n_envs=2, seed=0, vec_env_cls=kind)
        vec.reset()
        for _ in range(3):
            _, _, _, infos = vec.step([vec.action_space.sample() for _ in range(2)])
        print(f"  {kind.__name__}: 3 steps, info['scene'] has {len(infos[0]['scene'])} percepts")
        vec.close()
    seeds = range(100, 120)
    before = episode_lengths(None, seeds)
    print(f"random policy: mean episode length {statistics.mean(before):.1f}, {len(seeds)} seeds")
    env = make_vec_env(make_arena, n_envs=args.envs, seed=0, vec_env_cls=SubprocVecEnv)
    model = PPO("MlpPolicy", env, seed=0, verbose=0, device="cpu")
    model.learn(total_timesteps=args.steps)
    env.close()
    after = episode_lengths(model, seeds)
    reached = sum(length < 300 for length in after)
    print(
        f"PPO after {args.steps} steps: mean episode length {statistics.mean(after):.1f}, "
        f"platform reached in {reached}/{len(seeds)}"
    )


if __name__ == "__main__":
    main()
