"""Learner steps/s: the vector env (bots.vector.VectorEnv) vs SingleAgentEnv, side by side.

    python benchmarks/vector_env.py [--num-envs 1024] [--steps 200] [--rounds 5]

Both play the blind seat against ``random`` on the 2x2 window, taking a uniformly random action
from the action masks: the vector env ``--steps`` batched steps of ``--num-envs`` envs a round,
SingleAgentEnv the same number of learner steps in a plain loop (random actions drawn the same
way, autoresets included). Rounds alternate the two sides; medians and their ratio are printed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from bots.single import SingleAgentEnv
from bots.vector import VectorEnv


def masked_choice(masks: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A uniformly random allowed action per row (0 where none is allowed)."""
    scores = rng.random(masks.shape) * masks
    return scores.argmax(axis=1)


def vector_rate(num_envs: int, steps: int, seed: int) -> float:
    envs = VectorEnv(num_envs, seat="blind", opponent="random", window="2x2")
    rng = np.random.default_rng(seed)
    envs.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(masked_choice(envs.action_masks(), rng))
    return num_envs * steps / (time.perf_counter() - start)


def single_rate(steps: int, seed: int) -> float:
    env = SingleAgentEnv(seat="blind", opponent="random", window="2x2")
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, done, _, _ = env.step(int(masked_choice(env.action_masks()[None, :], rng)[0]))
        if done:
            env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=200, help="batched steps per round (default 200)")
    parser.add_argument("--single-steps", type=int, default=20_000, help="SingleAgentEnv steps per round")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    vector_rate(args.num_envs, 5, 0)  # warm: the opponent's tables
    ours, theirs = [], []
    for r in range(args.rounds):
        ours.append(vector_rate(args.num_envs, args.steps, r))
        theirs.append(single_rate(args.single_steps, r))
    a, b = statistics.median(ours), statistics.median(theirs)
    print(f"VectorEnv, {args.num_envs} envs  {a:12,.0f} steps/s  (median of {args.rounds} rounds)")
    print(f"SingleAgentEnv         {b:12,.0f} steps/s")
    print(f"ratio vector/single    {a / b:12.1f}x   (target: at least 20x)")


if __name__ == "__main__":
    main()
