"""The sequence form of every observation model (rbt_arena.equilibrium.general_tree): checked
against the paper's array-built tree where both apply, and solved where it fits."""

from __future__ import annotations

import numpy as np
import pytest

from rbt_arena.equilibrium import general_tree
from rbt_arena.equilibrium.plans import behaviour, best_response_value, realization
from rbt_arena.equilibrium.sequence_form import GameTree, size
from rbt_arena.rules.game import Game


@pytest.mark.parametrize("game", [Game(window=(3, 3)), Game(window=(3, 2)), Game(window=(2, 2)),
                                  Game(window=(1, 1), blind_first=False), Game(window=(0, 0)),
                                  Game(window=(2, 1), rotate=True)])
@pytest.mark.slow  # 3 s of tree walks
def test_the_general_count_is_the_paper_s_count_by_another_walk(game):
    assert general_tree.general_size(game) == size(game)


def _uniform_vs_best_response(tree: GameTree) -> tuple[float, float]:
    blind = realization(tree.blind, behaviour(tree.blind, np.ones(tree.blind.n_sequences)))
    sighted = realization(tree.sighted, behaviour(tree.sighted, np.ones(tree.sighted.n_sequences)))
    return best_response_value(tree, blind_plan=blind), best_response_value(tree, sighted_plan=sighted)


@pytest.mark.slow  # 10-15 s each: the general walk is Python
@pytest.mark.parametrize("game", [Game(window=(3, 3)), Game(window=(3, 3), blind_first=False), Game(window=(0, 0))])
def test_the_general_tree_is_the_paper_s_tree_where_both_apply(game):
    paper, general = GameTree.build(game), general_tree.build(game)
    assert (general.n_leaves, general.blind.n_sequences, general.sighted.n_sequences) == \
        (paper.n_leaves, paper.blind.n_sequences, paper.sighted.n_sequences)
    assert _uniform_vs_best_response(general) == pytest.approx(_uniform_vs_best_response(paper), abs=1e-12)


@pytest.mark.slow
def test_the_whole_board_in_view_both_blind_is_tic_tac_toe_and_its_value_is_a_draw():
    from rbt_arena.equilibrium.solve import solve

    eq = solve(Game(window=(3, 3), both_blind=True))
    assert eq.lower == pytest.approx(0.0, abs=1e-9) and eq.upper == pytest.approx(0.0, abs=1e-9)
    assert eq.exploitability < 1e-6


@pytest.mark.slow  # 2 s: it counts the tree before refusing
def test_a_tree_too_large_for_the_walk_is_refused_in_one_line():
    from rbt_arena.equilibrium.solve import unfit
    from rbt_arena.errors import NotEvaluable

    game = Game(window=(2, 2), both_blind=True)
    assert "93,269,699,664 terminal histories, over the 3,000,000 the general tree builder holds" in unfit(game)
    with pytest.raises(NotEvaluable, match="over the general tree builder's"):
        general_tree.build(game)


@pytest.mark.slow
def test_both_seats_blind_without_windows_has_a_certified_value(tmp_path, monkeypatch, capsys):
    """Blind tic-tac-toe for both seats (the 0x0 window): 1,363,905 terminal histories."""
    from tests.helpers import rbt_here

    code, out, _ = rbt_here("value", "--both-blind", "--window", "0x0", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 0 and "equilibrium (sequence-form LP; certified)" in out
    assert "game value: +0.4028 <= V <= +0.4028" in out  # 29/72: the first mover is ahead
    from rbt_arena.equilibrium.solve import solve

    eq = solve(Game(window=(0, 0), both_blind=True, blind_first=False))  # the same game, seats swapped
    assert eq.lower == pytest.approx(-29 / 72, abs=1e-9) and eq.upper == pytest.approx(-29 / 72, abs=1e-9)
