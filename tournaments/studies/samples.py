"""How many samples does the Q-mixture need? The particle study behind ``rbt samples``.

For each window and each number of particles ``n`` (1, 2, 4, ..., 1024), ``qmix`` with a
particle belief (``qmix:belief=particles:n=N``) plays ``episodes`` games against ``random``, and
exact ``qmix`` plays the same games: the same windows, the same sighted draws and the same
tie-breaking draws (the particle bot is given exact qmix's streams), so their difference is
measured on pairs. At each blind turn of the particle bot's games the study also computes the
exact posterior of that history, and records the total-variation distance to the particle
belief, whether the particle bot's move is one exact ``qmix`` would never make there, and the
bot's time per move.

The particle bot's games are played in batches by the fast runner (:class:`bots.batch.DrawnSeat`
and :meth:`rbt_arena.belief.particles.ParticleFilter.update_many`): the same games as one by one (``batched=False``), so
the same table, ten times sooner; ``us_per_move`` is then a batch's time over its moves.

    >>> rows = study([(2, 2)], [4], episodes=20, seed=0)
    >>> rows[0]["n"], rows[0]["episodes"]
    (4, 20)
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

import bots
from bots.batch import DrawnSeat, TableSeat, play_games, play_tables
from bots.builtin.belief_bots import QMixBot
from bots.play import play_game
from rbt_arena import memo
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.particles import total_variation
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.batch import RETURNS
from rbt_arena.rules.game import Game, Seat, size_text
from rbt_arena.rules.streams import game_seed
from tournaments.reports.figures import pyplot
from tournaments.statistics.stats import mean_ci

WINDOWS = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]
NS = [2**k for k in range(11)]
COLUMNS = ["window", "n", "episodes", "return", "return_ci95", "exact_qmix", "difference", "difference_ci95",
           "tv_mean", "tv_by_ply", "disagree", "regenerations_per_game", "us_per_move"]


class _Watch:
    """What the study records at each move of the particle bot's games, kept per game: the
    total-variation distance of its belief to the exact posterior of that history, whether
    exact ``qmix`` could make the move, and the belief's regeneration count."""

    def __init__(self, game: Game, games: int) -> None:
        self.truth = tracker("uniform", game.blind_first)
        self.exact = QMixBot()
        self.exact.reset(Seat.BLIND, np.random.default_rng(0), game)  # deterministic: it never draws
        self.first = 0  # the batch's first game
        self.tv: list[list[float]] = [[] for _ in range(games)]
        self.disagree: list[list[bool]] = [[] for _ in range(games)]
        self.regenerations = [0] * games
        self.nodes = [-1] * games  # each game's node of the exact tracker (-1: before its first window)

    def __call__(self, rows: np.ndarray, states: list, cells: np.ndarray) -> None:
        for g, (belief, own, seen), cell in zip((rows + self.first).tolist(), states, cells.tolist()):
            history = belief.history
            node = self.nodes[g] = self.truth.child(self.nodes[g], history[-2] if len(history) > 1 else None,
                                                    history[-1])
            exact = self.truth.beliefs[node]
            self.tv[g].append(total_variation(belief.distribution(), (exact.states, exact.probs)))
            self.disagree[g].append(bool(self.exact.info_policy((node, own, seen))[cell] == 0))
            self.regenerations[g] = belief.regenerations


@memo.function("samples study: exact qmix")
def exact_side(window: tuple[int, int], episodes: int, seed: int) -> tuple[tuple[int, ...], float]:
    """Exact ``qmix``'s returns in the cell's games and its exact value: the same for every n of
    a window, so computed once per process."""
    game = Game(window)
    records = play_games(bots.load("qmix"), bots.load("random"), game, [game_seed(seed, i) for i in range(episodes)])
    value = evaluate(as_blind_policy(bots.load("qmix")), bots.load("random"), game).expected_return
    return tuple(r.blind_return for r in records), value


class _OneByOne(QMixBot):
    """The particle bot played game by game (``study_cell(..., batched=False)``): each move timed,
    then shown to the watch as a batch of one."""

    def __init__(self, n: int, watch: _Watch) -> None:
        super().__init__(belief=f"particles:n={n}")
        self.watch, self.seconds, self.moves = watch, 0.0, 0

    def act(self, observation: dict, info: dict) -> int:
        start = time.perf_counter()
        cell = super().act(observation, info)
        self.seconds += time.perf_counter() - start
        self.moves += 1
        self.watch(np.zeros(1, dtype=np.int64), [self.info], np.array([cell]))
        return cell


def study_cell(window: tuple[int, int], n: int, episodes: int, seed: int, batched: bool = True) -> dict[str, Any]:
    """One (window, n) cell of the study (run in a worker process). The particle bot's games are
    played in batches (:class:`bots.batch.DrawnSeat`), or with ``batched=False`` one by one by
    :func:`bots.play_game`: the same games and numbers, only ``us_per_move`` differs."""
    game = Game(window)
    seeds = [game_seed(seed, i) for i in range(episodes)]
    exact_returns, exact_value = exact_side(window, episodes, seed)
    watch = _Watch(game, episodes)
    returns: list[int] = []
    if batched:
        particles = QMixBot(belief=f"particles:n={n}")
        particles.spec = "qmix"  # exact qmix's streams: the same tie-breaking draws, game by game
        seat = DrawnSeat(particles, game, watch)
        sighted = TableSeat.of(bots.load("random"), Seat.SIGHTED, game)
        assert sighted is not None
        for played in play_tables((seat, sighted), game, seeds):
            returns += RETURNS[Seat.BLIND][played.games.outcome].astype(int).tolist()
            watch.first += played.games.n
        seconds, moves = seat.seconds, seat.moves
    else:
        one = _OneByOne(n, watch)
        one.spec = "qmix"
        sighted_bot = bots.load("random")
        for g, s in enumerate(seeds):
            watch.first = g
            returns.append(play_game(one, sighted_bot, game, s).blind_return)
        seconds, moves = one.seconds, one.moves
    by_ply: dict[int, list[float]] = {}
    for tvs in watch.tv:
        for ply, tv in enumerate(tvs):
            by_ply.setdefault(ply, []).append(tv)
    mean, half = mean_ci(returns)
    diff, diff_half = mean_ci([a - b for a, b in zip(returns, exact_returns)])
    return {"window": size_text(window), "n": n, "episodes": episodes, "return": mean, "return_ci95": half,
            "exact_qmix": exact_value,
            "difference": diff, "difference_ci95": diff_half,
            "tv_mean": float(np.mean([tv for tvs in watch.tv for tv in tvs])),
            "tv_by_ply": [float(np.mean(by_ply[p])) for p in sorted(by_ply)],
            "disagree": float(np.mean([d for ds in watch.disagree for d in ds])),
            "regenerations_per_game": float(np.mean(watch.regenerations)),
            "us_per_move": 1e6 * seconds / max(moves, 1)}


def study(windows: Sequence[tuple[int, int]] = WINDOWS, ns: Sequence[int] = NS, episodes: int = 1000, seed: int = 0,
          jobs: int = 1, on_done: Callable[[], None] | None = None) -> list[dict[str, Any]]:
    """Every (window, n) cell, largest work first over ``jobs`` processes; rows in (window, n) order."""
    cells = [(w, n) for w in windows for n in ns]
    if jobs <= 1:
        rows = []
        for w, n in cells:
            rows.append(study_cell(w, n, episodes, seed))
            if on_done:
                on_done()
        return rows
    found: dict[tuple[tuple[int, int], int], dict[str, Any]] = {}
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(study_cell, w, n, episodes, seed): (w, n)
                   for w, n in sorted(cells, key=lambda c: -c[1])}
        for future, cell in futures.items():
            found[cell] = future.result()
            if on_done:
                on_done()
    return [found[c] for c in cells]


def answer(rows: list[dict[str, Any]], tolerance: float = 0.01) -> dict[str, dict[str, dict[str, Any] | None]]:
    """Per window, the smallest ``n`` whose paired difference from exact ``qmix`` is within
    ``tolerance`` (``"n"``), and the smallest whose whole 95 % interval is (``"confident"``);
    None where no n in the study is."""
    out: dict[str, dict[str, dict[str, Any] | None]] = {}
    for window in dict.fromkeys(r["window"] for r in rows):
        mine = [r for r in rows if r["window"] == window]
        out[window] = {
            "n": next((r for r in mine if abs(r["difference"]) <= tolerance), None),
            "confident": next((r for r in mine if abs(r["difference"]) + r["difference_ci95"] <= tolerance), None),
        }
    return out


def answer_lines(rows: list[dict[str, Any]], tolerance: float = 0.01) -> list[str]:
    """The answer per window, as ``rbt samples`` prints it."""
    lines, largest = [], max(r["n"] for r in rows)
    for window, found in answer(rows, tolerance).items():
        first, sure = found["n"], found["confident"]
        text = (f"window {window}: " + (f"n = {first['n']} is within {tolerance} of exact qmix "
                f"({first['difference']:+.3f} ± {first['difference_ci95']:.3f}, paired, 95 % CI)"
                if first else f"no n up to {largest} is within {tolerance} of exact qmix"))
        text += (f"; with its whole CI: n = {sure['n']}" if sure else f"; with its whole CI: no n up to {largest}")
        lines.append(text)
    return lines


def write(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """``samples.csv``, ``samples.md`` and, with matplotlib, ``samples_return.png`` and ``samples_tv.png``."""
    out.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = out / "samples.csv", out / "samples.md"
    with csv_path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (" ".join(f"{v:.4f}" for v in r[k]) if k == "tv_by_ply" else
                                 f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in COLUMNS})
    lines = ["| window | n | return (95% CI) | exact qmix | particle − exact (paired) | TV | disagree | "
             "regenerations / game | µs / move |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['window']} | {r['n']} | {r['return']:+.3f} ± {r['return_ci95']:.3f} | "
                     f"{r['exact_qmix']:+.3f} | {r['difference']:+.3f} ± {r['difference_ci95']:.3f} | "
                     f"{r['tv_mean']:.3f} | {r['disagree']:.3f} | {r['regenerations_per_game']:.2f} | "
                     f"{r['us_per_move']:.0f} |")
    md_path.write_text("\n".join(lines) + "\n")
    written = [csv_path, md_path]
    try:
        written += _plots(rows, out)
    except ImportError:
        pass
    return written


def _plots(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    plt = pyplot()
    paths = []
    for name, key, label in (("samples_return.png", "return", "mean return against random"),
                             ("samples_tv.png", "tv_mean", "TV distance to the exact posterior")):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for window in dict.fromkeys(r["window"] for r in rows):
            mine = [r for r in rows if r["window"] == window]
            ns = [r["n"] for r in mine]
            if key == "return":
                line = ax.errorbar(ns, [r["return"] for r in mine], yerr=[r["return_ci95"] for r in mine], fmt="o-",
                                   capsize=3, label=window)
                ax.axhline(mine[0]["exact_qmix"], color=line[0].get_color(), ls="--", lw=1)
            else:
                ax.plot(ns, [r["tv_mean"] for r in mine], "o-", label=window)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("particles n")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(title="window", fontsize=8)
        if key == "return":
            ax.set_title("qmix with n particles (points) and exact qmix (dashed)", fontsize=9)
        fig.tight_layout()
        fig.savefig(out / name, dpi=130)
        plt.close(fig)
        paths.append(out / name)
    return paths
