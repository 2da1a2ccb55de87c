"""Monte Carlo experiments on the tournament's game runner, and the paper's per-step metrics.

    >>> rows = monte_carlo("qmix", "random", Game(window=(2, 2)), episodes=100, seed=0)
    >>> len(rows)
    100

Episode ``i`` has the seed ``game_seed(seed, i)`` (:mod:`rbt_arena.rules.streams`), whatever the number
of workers; every blind policy meets the same windows and sighted draws in episode ``i``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from bots.base import allowed_cells, known_board
from rbt_arena.belief.nodes import tracker
from rbt_arena.fully_observable.qvalues import maximisers, mixture_values, most_probable, q_table
from rbt_arena.rules.game import Game, Seat, replay
from tournaments.running import runner
from tournaments.running.players import Referee
from tournaments.running.schedule import Games


def monte_carlo(blind: str, sighted: str, game: Game, episodes: int, seed: int, **options: Any) -> list[dict[str, Any]]:
    """Play ``episodes`` seeded games of ``blind`` against ``sighted``; rows in episode order.
    ``options``: ``jobs`` and ``on_done`` of :func:`monte_carlo_many`."""
    return monte_carlo_many([blind], sighted, game, episodes, seed, **options)[blind]


def monte_carlo_many(
    blinds: list[str],
    sighted: str,
    game: Game,
    episodes: int,
    seed: int,
    jobs: int = 1,
    on_done: Callable[[int], None] | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """:func:`monte_carlo` for several blind bots in one run of the workers (the same games);
    ``on_done`` is told how many games each finished batch held."""
    pending = [Games(blind, sighted, [range(episodes)], seed) for blind in blinds]
    rows: dict[str, list[dict[str, Any]]] = {blind: [] for blind in blinds}

    def collect(done: list[dict[str, Any]]) -> None:
        for row in done:
            rows[row["blind"]].append(row)
        if on_done:
            on_done(len(done))

    runner.run(pending, game, Referee(move_timeout=None), jobs, collect)
    return {blind: sorted(r, key=lambda r: r["game_index"]) for blind, r in rows.items()}


def blind_histories(row: dict[str, Any], game: Game = Game()):
    """Replay a stored game: yield ``(history, true board)`` at each blind turn."""
    for state in replay(game, row["moves"], row["windows"]):
        if state.to_move is Seat.BLIND and not state.needs_window:
            yield state.blind_history(), state.board_text()


@dataclass
class StepMetrics:
    """The paper's metrics at one blind timestep, averaged over the episodes that reach it."""

    t: int
    episodes: int
    iou: float
    m_alt: float


def paper_metrics(rows: list[dict[str, Any]], opponent_model: str = "uniform") -> list[StepMetrics]:
    """Per timestep t: IoU of A_mix and A_max and the value margin M_alt (the paper's Fig. 3)."""
    Q = q_table(opponent_model)
    track = tracker(opponent_model, True)
    game = Game()
    per_t: dict[int, list[tuple[float, float]]] = {}
    for row in rows:
        for t, (history, _) in enumerate(blind_histories(row)):
            belief = track.belief(history)
            allowed = allowed_cells(*known_board(history, game))
            q_mix = mixture_values(belief.states, belief.probs, Q)
            a_mix = set(maximisers(q_mix, allowed).tolist())
            a_max = set(maximisers(Q[most_probable(belief.states, belief.probs)].mean(axis=0), allowed).tolist())
            iou = len(a_mix & a_max) / len(a_mix | a_max)
            m_alt = q_mix[next(iter(a_mix))] - float(np.mean([q_mix[a] for a in a_max]))
            per_t.setdefault(t, []).append((iou, m_alt))
    return [StepMetrics(t, len(v), float(np.mean([x[0] for x in v])), float(np.mean([x[1] for x in v])))
            for t, v in sorted(per_t.items())]


__all__ = ["StepMetrics", "blind_histories", "monte_carlo", "monte_carlo_many", "paper_metrics"]
