"""The fast informed bound: its table against a plain recursion over the rule, its place between
the optimal value and QMDP's at every belief, and the ``fib`` bot evaluated exactly."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import bots
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.exact.fib import fib_table
from rbt_arena.fully_observable.qvalues import q_table
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game, Seat, geometry, replay
from rbt_arena.rules.positions import INDEX, MOVER, X
from rbt_arena.rules.streams import game_seed

GEO = geometry(3, 3, 3)


def _brute(window: tuple[int, int], leaf=None):
    """The bound by its definition, recursively on masks with Geometry.place (the uniform model:
    each empty cell alike), independent of the position tables; with ``leaf`` (a Q row of the
    blind seat's marks and the opponent's), one step of the rule over it instead."""
    placements = Game(window).placements

    @cache
    def alpha(own: int, other: int) -> tuple[float, ...]:
        row = []
        for a in range(9):
            own1, ended = GEO.place(own, other, a)
            if ended is not None:
                row.append({"illegal": -1.0, "win": 1.0, "draw": 0.0}[ended.value])
                continue
            empty = [c for c in range(9) if not (own1 | other) >> c & 1]
            p = 1.0 / len(empty)
            ends, going = 0.0, []
            for c in empty:
                other1, reply = GEO.place(other, own1, c)
                if reply is not None:
                    ends += p * (-1.0 if reply.value == "win" else 0.0)
                else:
                    going.append(other1)
            per_placement = []
            for cells in placements:
                groups: dict[tuple, list[int]] = {}
                for other1 in going:
                    groups.setdefault(tuple((own1 >> c & 1, other1 >> c & 1) for c in cells), []).append(other1)
                per_placement.append(sum(max(sum(p * (leaf or alpha)(own1, o)[b] for o in group) for b in range(9))
                                         for group in groups.values()))
            row.append(ends + sum(per_placement) / len(per_placement))
        return tuple(row)

    return alpha


@pytest.mark.parametrize("window", [(2, 2), pytest.param((1, 1), marks=pytest.mark.slow),
                                    pytest.param((3, 1), marks=pytest.mark.slow)])
def test_the_table_is_the_definition_on_every_position(window):
    table, alpha = fib_table("uniform", window), _brute(window)
    checked = 0
    for (x, o), i in INDEX.items():
        if GEO.has_line(x) or GEO.has_line(o) or x | o == GEO.full:
            continue
        own, other = (x, o) if MOVER[i] == X else (o, x)
        assert np.allclose(table[i], alpha(own, other), atol=1e-12), (x, o)
        checked += 1
    assert checked > 4000


LEARNED = "net:model=models/q_3x3_k3.npz"


def test_on_a_learned_q_the_rule_is_applied_once_over_it():
    """fib:q=net: α_a(s) = r + Σ_o max_a' Σ_s' T O Q(s', a'), the learned Q's table as Q, against
    the definition at every position with the blind seat (X) to move."""
    from rbt_arena.exact.fib import informed_backup

    learned = q_table("uniform", LEARNED)
    table = informed_backup(LEARNED, "uniform", (2, 2))
    alpha = _brute((2, 2), leaf=lambda own, other: learned[INDEX[(own, other)]])
    checked = 0
    for (x, o), i in INDEX.items():
        if MOVER[i] != X or GEO.has_line(x) or GEO.has_line(o) or x | o == GEO.full:
            continue
        assert np.allclose(table[i], alpha(x, o), atol=1e-9), (x, o)
        checked += 1
    assert checked > 2000
    assert not np.allclose(table, fib_table("uniform", (2, 2)))


def test_fib_on_the_shipped_learned_q_is_evaluated_exactly():
    """Its exact values are docs/reproduction.md's; a Q kind fib has no rule for is refused."""
    game = Game(window=(2, 2))
    value = evaluate(as_blind_policy(bots.load(f"fib:q={LEARNED}")), bots.load("random"), game).expected_return
    assert value == pytest.approx(0.880015, abs=1e-6)  # qmix on it: 0.656535; fib: 0.880585
    with pytest.raises(bots.BotLoadError, match="fib takes q=expectimax"):
        bots.load("fib:q=minimax")


SLOW_BOUNDS = [((0, 0), "uniform"), ((1, 1), "uniform"), ((3, 2), "uniform"), ((0, 0), "minimax"), ((1, 1), "minimax"),
               ((2, 2), "minimax")]


@pytest.mark.parametrize("window, model", [((2, 2), "uniform"), ((3, 2), "minimax")] + [
    pytest.param(w, m, marks=pytest.mark.slow) for w, m in SLOW_BOUNDS])
def test_at_every_belief_the_bound_lies_between_the_optimal_value_and_qmdp(window, model):
    game = Game(window)
    alpha, Q = fib_table(model, window), q_table(model)
    solver = Solver(game, model)
    solver.solve(use_cache=False)
    t = solver.tracker
    checked = 0
    for i in range(30):
        record = bots.play_game(bots.load("random"), bots.load("random"), game, game_seed(2, i))
        node = -1
        for state in replay(game, record.moves, record.windows):
            if state.to_move is not Seat.BLIND or state.needs_window:
                continue
            history = state.blind_history()
            node = t.child(node, history[-2] if len(history) > 1 else None, history[-1])
            belief = t.beliefs[node]
            optimal = solver.values(node).max()
            fib = (belief.probs @ alpha[belief.states]).max()
            qmdp = (belief.probs @ Q[belief.states]).max()
            assert optimal - 1e-9 <= fib <= qmdp + 1e-9, (history, optimal, fib, qmdp)
            checked += 1
    assert checked > 60


def test_with_the_whole_board_in_view_the_bound_is_qmdp_and_without_a_window_it_is_lower():
    assert np.allclose(fib_table("uniform", (3, 3)), q_table("uniform"), atol=1e-12)
    assert fib_table("uniform", (0, 0))[0].max() < fib_table("uniform", (2, 2))[0].max() < q_table("uniform")[0].max()


# The exact values against random at the paper's windows (rbt evaluate; docs/reproduction.md).
FIB_VALUES = {(1, 1): (0.2242, 0.3636, 0.4683), (2, 1): (0.4558, 0.5455, 0.6021), (2, 2): (0.8029, 0.8806, 0.8852),
              (3, 1): (0.6323, 0.7029, 0.735), (3, 2): (0.9553, 0.9764, 0.9831)}


@pytest.mark.parametrize("window", [w if w == (2, 2) else pytest.param(w, marks=pytest.mark.slow) for w in FIB_VALUES])
def test_the_fib_bot_is_evaluated_exactly_between_qmix_and_optimal(window):
    game = Game(window=window)
    value = tuple(round(evaluate(as_blind_policy(bots.load(spec)), bots.load("random"), game).expected_return, 4)
                  for spec in ("qmix", "fib", "optimal"))
    assert value == FIB_VALUES[window]


def test_fib_refuses_what_its_table_does_not_cover():
    for game, message in ((Game.make(board="4x4"), "plays the 3x3 board with one blind seat only"),
                          (Game(window=(1, 1), both_blind=True), "one blind seat only")):
        with pytest.raises(Exception, match=message):
            bots.load("fib").reset(Seat.BLIND, np.random.default_rng(0), game)


def test_under_chosen_sensing_fib_chooses_its_windows_by_voi_on_its_bound():
    game = Game(window=(2, 2), sensing="chosen")
    value = tuple(round(evaluate(as_blind_policy(bots.load(spec), game), bots.load("random"), game).expected_return, 6)
                  for spec in ("qmix:sense=voi", "fib:sense=voi", "optimal"))
    assert value == (0.974007, 0.976562, 0.984375)
