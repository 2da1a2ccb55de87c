"""Train a fully observable Q with Stable-Baselines3's DQN, and save it for ``q=net:model=PATH``.

    python examples/train_q.py --board 8x8 --k 5 --minutes 35 --gamma 0.95 --n-steps 3 --out q_8x8_k5.npz
    python examples/train_q.py --board 3x3 --k 3 --minutes 5 --out q_3x3.npz   # then measured against exact Q

The fully observable game is the env with a window the size of the board: the blind seat sees
every mark, so its Q is the paper's Q(s, a). DQN trains on :class:`bots.vector.VectorEnv` (through
:class:`bots.vector_sb3.SB3VecEnv`, ``--num-envs`` games stepped as one batch) against
``--opponent`` (``random``, the uniform model, or ``minimax``), its input the blind seat's marks and
the opponent's as two 0/1 planes, undiscounted (the Q of a move is the game's expected final
return). The action mask is not used: a move onto an occupied cell loses at once, so the network
learns −1 there, the paper's convention. ``--opening N`` starts each game after up to N random
moves of the learner (exploring starts: the vector env's ``opening``), so that positions good play
avoids are trained on too. It shows a progress bar, stops after ``--minutes`` of
training (``--checkpoint`` continues a run of an earlier session), saves the network (weights
and what it was trained for, as
:class:`rbt_arena.fully_observable.network.QNetwork`) and draws its learning curve (mean return of
the last 1,000 games, every ``--every`` steps) beside the model (``.png``). Where exact Q exists
(3x3; 4x4 with k = 3 or 4) ``--check`` then prints how often the network's best move is an exact
best move over every position where the blind seat is to move
(:func:`rbt_arena.fully_observable.agreement.best_move_agreement`); beyond, the score of greedy play
with the whole board in view against the opponent, beside the search Q's on the same seeds.
Needs ``pip install -e ".[rl]"`` and matplotlib (``.[plots]``) for the curve.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import ConstantSchedule
from stable_baselines3.common.vec_env import VecEnvWrapper, VecMonitor

from bots.vector import VectorEnv
from bots.vector_sb3 import SB3VecEnv
from rbt_arena.fully_observable.agreement import best_move_agreement
from rbt_arena.fully_observable.network import QNetwork
from rbt_arena.rules.game import Game


class Planes(VecEnvWrapper):
    """The blind seat's observation as the network's input: its marks and the opponent's, each a
    0/1 plane of the board's cells (with the whole board in view, the window shows every mark)."""

    def __init__(self, venv, cells: int) -> None:
        self.cells = cells
        super().__init__(venv, observation_space=spaces.Box(0.0, 1.0, (2 * cells,), np.float32))

    def _features(self, obs: Any) -> np.ndarray:
        planes = obs["observation"]  # (n, rows, cols, 4): own marks, the window's opponent marks, ...
        n = planes.shape[0]
        return np.concatenate([planes[..., 0].reshape(n, -1), planes[..., 1].reshape(n, -1)], 1).astype(np.float32)

    def reset(self) -> np.ndarray:
        return self._features(self.venv.reset())

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = self._features({k: v[None] for k, v in
                                                               info["terminal_observation"].items()})[0]
        return self._features(obs), rewards, dones, infos


class Training(BaseCallback):
    """A progress bar over the time budget, a point of the learning curve every ``every`` steps,
    and the stop when the budget is spent."""

    def __init__(self, seconds: float, every: int) -> None:
        super().__init__()
        self.seconds, self.every, self.next = seconds, every, every
        self.curve: list[tuple[int, float]] = []

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()
        self.bar = Progress(TextColumn("training"), BarColumn(), TextColumn("{task.fields[steps]:,} steps"),
                            TextColumn("mean return {task.fields[ret]}"), TimeRemainingColumn())
        self.bar.start()
        self.task = self.bar.add_task("dqn", total=self.seconds, steps=0, ret="—")

    def fraction(self) -> float:
        """The share of the time budget spent."""
        start = getattr(self, "start", None)
        return 0.0 if start is None else min(1.0, (time.perf_counter() - start) / self.seconds)

    def _mean_return(self) -> float | None:
        episodes = self.model.ep_info_buffer
        return float(np.mean([e["r"] for e in episodes])) if episodes else None

    def _on_step(self) -> bool:
        elapsed = time.perf_counter() - self.start
        if self.num_timesteps >= self.next:
            self.next += self.every
            mean = self._mean_return()
            if mean is not None:
                self.curve.append((self.num_timesteps, mean))
        mean = self._mean_return()
        self.bar.update(self.task, completed=min(elapsed, self.seconds), steps=self.num_timesteps,
                        ret="—" if mean is None else f"{mean:+.3f}")
        return elapsed < self.seconds

    def _on_training_end(self) -> None:
        self.bar.stop()


def export(model: DQN, game: Game, opponent: str) -> QNetwork:
    """The DQN's Q network as numpy layers (``torch.nn.Linear`` keeps ``(out, in)`` weights)."""
    linear = [m for m in model.q_net.q_net if isinstance(m, torch.nn.Linear)]
    layers = tuple((m.weight.detach().cpu().numpy().T.copy(), m.bias.detach().cpu().numpy().copy()) for m in linear)
    return QNetwork(game.rows, game.cols, game.k, "uniform" if opponent == "random" else opponent, game.blind_first,
                    layers, float(model.gamma))


def strength(path: Path, game: Game, opponent: str, games: int = 200) -> dict[str, float]:
    """Where exact Q does not exist: the mean score (win 1, draw ½, loss 0) of greedy play with
    the whole board in view against ``opponent``, on the network's Q and on the search Q, on the
    same ``games`` seeds (``qmix`` with a window the size of the board is greedy on one board's Q)."""
    import bots
    from bots.play import play_game

    specs = {"learned": f"qmix:q=net:model={path}", "search": "qmix"}
    return {name: float(np.mean([(play_game(bots.load(spec), bots.load(opponent), game, seed).blind_return + 1) / 2
                                 for seed in range(games)]))
            for name, spec in specs.items()}


def plot(curve: list[tuple[int, float]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    if curve:
        ax.plot([s for s, _ in curve], [r for _, r in curve])
    ax.set_xlabel("steps")
    ax.set_ylabel("mean return, last 1,000 games")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--board", default="3x3")
    parser.add_argument("--k", type=int, default=3)
    parser.add_argument("--opponent", default="random", choices=["random", "minimax"])
    parser.add_argument("--minutes", type=float, default=10.0, help="training time (default 10)")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--hidden", type=int, default=256, help="units in each of the two hidden layers")
    parser.add_argument("--every", type=int, default=20_000, help="steps between points of the curve")
    parser.add_argument("--lr", type=float, default=None,
                        help="Adam's learning rate (default 5e-4; a resumed run keeps its own unless given)")
    parser.add_argument("--epsilon", type=float, default=0.1,
                        help="the exploration rate after the first fifth of the run, and all through a resumed "
                             "one (default 0.1; more explores positions good play avoids)")
    parser.add_argument("--gradient-steps", type=int, default=1, help="gradient steps per batch of env steps")
    parser.add_argument("--gamma", type=float, default=1.0, help="the discount (default 1: the game's return)")
    parser.add_argument("--n-steps", type=int, default=1, help="the n of DQN's n-step returns (default 1)")
    parser.add_argument("--opening", type=int, default=0,
                        help="exploring starts: each game begins after up to this many random moves of the learner "
                             "(default 0; covers positions that play from the empty board rarely reaches)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--check", action="store_true",
                        help="measure the best moves against exact Q (beyond 16 cells: play, beside the search Q)")
    parser.add_argument("--check-games", type=int, default=200, help="games of the check beyond 16 cells")
    parser.add_argument("--out", type=Path, default=None, help="the model (default q_<board>_k<k>.npz)")
    parser.add_argument("--checkpoint", type=Path, default=None,
                        help="an SB3 .zip to continue training from, if it exists, and to save to at the end "
                             "(training longer than a session: run again with the same --checkpoint)")
    args = parser.parse_args()
    game = Game.make(board=args.board, k=args.k, window=args.board)
    out = args.out or Path(f"q_{args.board}_k{args.k}.npz")
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    envs = VecMonitor(Planes(SB3VecEnv(VectorEnv(args.num_envs, "blind", args.opponent, "planes", "same_step",
                                                 opening=args.opening, **game.to_dict()), seed=args.seed),
                             game.geometry.cells))
    resumed = args.checkpoint is not None and args.checkpoint.is_file()
    if resumed:
        rate = {} if args.lr is None else {"learning_rate": args.lr, "lr_schedule": ConstantSchedule(args.lr)}
        # The saved run keeps its n-step buffer's settings (replay_buffer_kwargs), so SB3's warning
        # that n_steps is ignored on load does not apply.
        warnings.filterwarnings("ignore", message="`n_steps=.*` is ignored because a custom")
        model = DQN.load(args.checkpoint, env=envs, device="cpu", custom_objects=rate)
        print(f"continuing {args.checkpoint} after {model.num_timesteps:,} steps")
    else:
        model = DQN("MlpPolicy", envs, learning_rate=args.lr or 5e-4, buffer_size=200_000, learning_starts=2_000,
                    batch_size=256, gamma=args.gamma, n_steps=args.n_steps, train_freq=1,
                    gradient_steps=args.gradient_steps, target_update_interval=2_000,
                    policy_kwargs={"net_arch": [args.hidden, args.hidden]}, seed=args.seed, stats_window_size=1_000,
                    device="cpu")
    training = Training(60 * args.minutes, args.every)
    # The budget is time, not steps: exploration falls from 1 to --epsilon over its first fifth (and
    # stays there: the Q of positions good play avoids is measured too); a resumed run stays there.
    floor = args.epsilon

    def exploration(_: float) -> float:
        return floor if resumed else max(floor, 1.0 - (1.0 - floor) * training.fraction() / 0.2)

    model.exploration_schedule = exploration
    model.learn(total_timesteps=10**12, callback=training, reset_num_timesteps=not resumed)
    if args.checkpoint is not None:
        model.exploration_schedule = ConstantSchedule(floor)  # picklable, as a resumed run explores
        model.save(args.checkpoint)
    net = export(model, game, args.opponent)
    out.parent.mkdir(parents=True, exist_ok=True)
    net.save(out)
    size = out.stat().st_size
    print(f"saved {net.describe()} to {out} ({size / 1e6:.2f} MB) after {model.num_timesteps:,} steps")
    plot(training.curve, out.with_suffix(".png"), f"DQN, {args.board} k={args.k} against {args.opponent}")
    print(f"learning curve: {out.with_suffix('.png')}")
    if args.check:
        if game.geometry.cells > 16:  # no exact Q to check against: play it, beside the search Q
            scores = strength(out, game, args.opponent, args.check_games)
            print(f"greedy with the board in view against {args.opponent}, {args.check_games} games: learned Q scores "
                  f"{scores['learned']:.3f}, the search Q {scores['search']:.3f}")
        else:
            share, positions = best_move_agreement(net)
            print(f"best move agrees with exact Q's on {share:.1%} of {positions:,} positions (blind to move)")


if __name__ == "__main__":
    main()
