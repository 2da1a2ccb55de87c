"""The sequence form folded by the board's symmetries (rbt_arena.equilibrium.folded): the same tree
with no symmetry, the same values with them."""

from __future__ import annotations

import numpy as np
import pytest

from rbt_arena.equilibrium import folded
from rbt_arena.equilibrium.plans import behaviour, best_response_value, realization
from rbt_arena.equilibrium.sequence_form import GameTree
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.rules.game import Game, Seat

GAMES = [Game(window=(3, 3)),
         pytest.param(Game(window=(3, 3), blind_first=False), marks=pytest.mark.slow),  # 1 s each
         pytest.param(Game(window=(0, 0)), marks=pytest.mark.slow),
         pytest.param(Game(window=(3, 2), blind_first=False), marks=pytest.mark.slow)]  # 4.7 M histories: 10 s


@pytest.mark.parametrize("game", GAMES, ids=str)
def test_folding_by_the_identity_alone_is_the_whole_tree_array_for_array(game):
    identity = folded.Symmetries.of(game, (tuple(range(9)),))
    tree = folded.build(game, symmetries=identity, chunk=10**9, merge=False)  # one part: the same order
    whole = GameTree.build(game)
    for name in ("parent", "first", "action", "infoset", "depth", "position"):
        for seat in ("blind", "sighted"):
            assert np.array_equal(getattr(getattr(tree, seat), name), getattr(getattr(whole, seat), name)), (seat, name)
    for name in ("leaf_blind", "leaf_sighted", "leaf_value", "blind_keys", "sighted_keys"):
        assert np.array_equal(getattr(tree, name), getattr(whole, name)), name


@pytest.mark.parametrize("game, chunk", [(Game(window=(3, 3)), 2000),
                                         pytest.param(Game(window=(3, 2), blind_first=False), 20_000,
                                                      marks=pytest.mark.slow)], ids=str)
def test_a_tree_built_in_parts_is_the_same_tree(game, chunk):
    """A turn expands its frontier a range of sequences at a time: the same sets and sequences,
    numbered the same, and the same terminal entries (in another order, so the same checksum)."""
    from rbt_arena.equilibrium.strategies import tree_checksum

    whole, parts = folded.build(game, chunk=10**9), folded.build(game, chunk=chunk)
    for seat in ("blind", "sighted"):
        for name in ("parent", "first", "action", "infoset", "depth", "position"):
            assert np.array_equal(getattr(getattr(whole, seat), name), getattr(getattr(parts, seat), name))
    for name in ("blind_keys", "sighted_keys", "blind_stab", "sighted_stab", "blind_share", "sighted_share",
                 "blind_set_stab", "sighted_set_stab"):
        assert np.array_equal(getattr(whole, name), getattr(parts, name)), name
    entries = [np.lexsort((t.leaf_value, t.leaf_sighted, t.leaf_blind)) for t in (whole, parts)]
    assert not np.array_equal(whole.leaf_blind, parts.leaf_blind)  # the parts did reorder them
    for name in ("leaf_blind", "leaf_sighted", "leaf_value"):
        assert np.array_equal(getattr(whole, name)[entries[0]], getattr(parts, name)[entries[1]]), name
    assert tree_checksum(whole) == tree_checksum(parts)


def test_the_groups_are_the_windows_symmetries():
    assert [folded.Symmetries.of(Game(window=w)).n for w in ((3, 3), (2, 2), (0, 0), (3, 1), (2, 1), (1, 1), (3, 2))] \
        == [8, 8, 8, 4, 4, 8, 4]


def _symmetric_blind_uniform(tree) -> np.ndarray:
    """The blind seat's uniform random play over its allowed cells, on the folded sequences: an
    orbit of m cells gets m times one cell's share."""
    m = tree.multiplicity(Seat.BLIND)
    return realization(tree.blind, behaviour(tree.blind, m))


def _minimax_sighted(tree) -> np.ndarray:
    """The sighted minimax policy (a symmetric one) on the folded sequences: m times a cell's
    probability at the set's canonical position."""
    s = tree.sighted
    probs = policy_table("minimax")[s.position[s.infoset], s.action] * tree.multiplicity(Seat.SIGHTED)[1:]
    return realization(s, np.concatenate([[1.0], probs]))


@pytest.mark.parametrize("game", GAMES, ids=str)
def test_best_responses_to_symmetric_strategies_are_the_whole_trees(game):
    """A symmetric strategy's best response is worth the same on the folded tree as on the whole
    one: uniform blind play, and the minimax sighted seat."""
    tree, whole = folded.build(game), GameTree.build(game)
    assert tree.n_leaves < whole.n_leaves / 3
    uniform = realization(whole.blind, behaviour(whole.blind, np.ones(whole.blind.n_sequences)))
    assert best_response_value(tree, blind_plan=_symmetric_blind_uniform(tree)) == pytest.approx(
        best_response_value(whole, blind_plan=uniform), abs=1e-12)
    table = policy_table("minimax")
    minimax = realization(whole.sighted, np.concatenate([[1.0], table[whole.sighted.position[whole.sighted.infoset],
                                                                       whole.sighted.action]]))
    assert best_response_value(tree, sighted_plan=_minimax_sighted(tree)) == pytest.approx(
        best_response_value(whole, sighted_plan=minimax), abs=1e-12)


@pytest.mark.slow  # 15 s: four trees of 1-8 million folded terminal histories
@pytest.mark.parametrize("game", [Game(window=(3, 2)), Game(window=(3, 1), blind_first=False)], ids=str)
def test_windows_that_tell_nothing_made_one_keep_every_best_response(game):
    """Windows that show only cells whose content the blind seat knows are one observation: the
    blind seat's best response loses nothing by it (against minimax, uniform random and a
    random history-dependent sighted strategy), and neither does the sighted seat's, and the tree has as many entries as
    fewer terminal histories by ``size(merge=True)``'s count too."""
    from rbt_arena.equilibrium.sequence_form import size

    merged, apart = folded.build(game), folded.build(game, merge=False)
    assert merged.merged and merged.n_leaves < apart.n_leaves
    assert size(game, merge=True)[0] < size(game)[0]

    def uniform_sighted(tree):
        m = tree.multiplicity(Seat.SIGHTED)
        return realization(tree.sighted, behaviour(tree.sighted, m))

    # the sighted seat never sees a window: its sequences are the same in both trees, so any of
    # its strategies is one of both, history-dependent ones too
    assert np.array_equal(merged.sighted.first, apart.sighted.first)
    assert np.array_equal(merged.sighted.action, apart.sighted.action)
    weights = np.random.default_rng(7).random(merged.sighted.n_sequences) ** 4  # far from uniform

    def random_sighted(tree):
        return realization(tree.sighted, behaviour(tree.sighted, weights * tree.multiplicity(Seat.SIGHTED)))

    for sighted in (_minimax_sighted, uniform_sighted, random_sighted):
        assert best_response_value(merged, sighted_plan=sighted(merged)) == pytest.approx(
            best_response_value(apart, sighted_plan=sighted(apart)), abs=1e-12)
    assert best_response_value(merged, blind_plan=_symmetric_blind_uniform(merged)) == pytest.approx(
        best_response_value(apart, blind_plan=_symmetric_blind_uniform(apart)), abs=1e-12)


def test_a_folded_strategy_is_a_distribution_at_every_set():
    """m(s) counts the cells a folded sequence stands for: they add up to the set's allowed cells."""
    tree = folded.build(Game(window=(0, 0)))
    for seat, player in ((Seat.BLIND, tree.blind), (Seat.SIGHTED, tree.sighted)):
        m = tree.multiplicity(seat)
        per_set = np.add.reduceat(m[1:], player.first[:-1] - 1)
        assert per_set.min() >= 1 and per_set.max() <= 9 and np.all(m[1:] >= 1)


@pytest.mark.slow  # 2-5 s each: the LP
@pytest.mark.parametrize("game, value", [(Game(window=(3, 3)), 0.0), (Game(window=(0, 0)), -97 / 113)], ids=str)
def test_the_folded_lp_gives_the_games_value(game, value):
    pytest.importorskip("scipy")
    from rbt_arena.equilibrium.solve import solve_tree

    eq = solve_tree(folded.build(game))
    assert eq.lower == pytest.approx(value, abs=1e-9) and eq.upper == pytest.approx(value, abs=1e-9)


@pytest.mark.slow  # 35 s: the LP on 1.2 million folded terminal histories
def test_the_folded_lp_gives_the_value_at_3x2_sighted_first():
    pytest.importorskip("scipy")
    from rbt_arena.equilibrium.solve import solve_tree

    eq = solve_tree(folded.build(Game(window=(3, 2), blind_first=False)))
    assert eq.lower == pytest.approx(-0.25, abs=1e-9) and eq.upper == pytest.approx(-0.25, abs=1e-9)


def _solved_on_folded_tree(monkeypatch, game):
    """The equilibrium bot's equilibrium for ``game`` made a folded one (PCFR+, a few hundred
    iterations), as the shipped strategies are."""
    import rbt_arena.equilibrium.solve as solve
    from rbt_arena.equilibrium.solver import Solver
    from rbt_arena.equilibrium.strategies import certify, rounded

    tree = folded.build(game)
    solver = Solver(tree, "pcfr+")
    solver.run(target=1e-3, check_every=50)
    blind, sighted = rounded(tree, *solver.averages())
    eq = solve.Equilibrium(tree, blind, sighted, *certify(tree, blind, sighted), 0.0, "pcfr+ (test)")
    monkeypatch.setitem(solve._SOLVED, game, eq)
    return eq


@pytest.mark.slow  # 4 s each: the exact engines over the bot's information sets
@pytest.mark.parametrize("game", [Game(window=(3, 3)), Game(window=(3, 3), blind_first=False)], ids=str)
def test_the_equilibrium_bot_on_a_folded_tree_plays_its_strategies_exactly(monkeypatch, game):
    """On a folded tree the bot finds its sets through frames: its exact value (the game's exact
    engine, playing every cell of every set) against minimax and against its best response are the
    folded tree's own (the realization plans on the orbits)."""
    import bots
    from rbt_arena.exact.best_response import best_response
    from rbt_arena.exact.evaluation import evaluate

    eq = _solved_on_folded_tree(monkeypatch, game)
    plan = realization(eq.tree.blind, eq.blind)
    against_minimax = float(plan @ (eq.tree.payoff() @ _minimax_sighted(eq.tree)))
    assert evaluate(bots.load("equilibrium"), bots.load("minimax"), game).expected_return == pytest.approx(
        against_minimax, abs=1e-9)
    assert best_response(bots.load("equilibrium"), game).evaluation().expected_return == pytest.approx(
        eq.lower, abs=1e-9)


@pytest.mark.slow  # 3-4 s: 4,000 games
def test_the_sighted_equilibrium_bot_on_a_folded_tree_plays_in_every_frame(monkeypatch):
    """Sighted, the bot follows the moves through frames: against uniform random play its
    average return is the folded tree's (many games: a frame gone wrong plays another strategy)."""
    import bots

    game = Game(window=(3, 3))
    eq = _solved_on_folded_tree(monkeypatch, game)
    records = bots.play_games(bots.load("random"), bots.load("equilibrium"), game, range(4000))
    assert all(r.error is None for r in records)
    mean = np.mean([r.outcome.blind_return for r in records])
    sighted_plan = realization(eq.tree.sighted, eq.sighted)
    expected = float(_symmetric_blind_uniform(eq.tree) @ (eq.tree.payoff() @ sighted_plan))
    assert abs(mean - expected) < 4 * 1.0 / np.sqrt(4000)


def test_the_equilibrium_bot_finds_every_set_of_a_folded_tree_in_either_seat(monkeypatch):
    """The quick sibling of the two above: games in both seats through the frames, none failing."""
    import bots

    game = Game(window=(3, 3))
    _solved_on_folded_tree(monkeypatch, game)
    for blind, sighted in (("equilibrium", "random"), ("random", "equilibrium")):
        records = bots.play_games(bots.load(blind), bots.load(sighted), game, range(200))
        assert all(r.error is None for r in records)


@pytest.mark.slow  # 8 s: PCFR+ on 1.1 million folded terminal histories, then 600 games
def test_the_equilibrium_bot_finds_its_sets_where_windows_that_tell_nothing_are_one(monkeypatch):
    """At 3x2 blind first the two windows of the empty board are one observation: the blind bot
    enters it from either, and both seats play whole games."""
    import bots

    game = Game(window=(3, 2))
    eq = _solved_on_folded_tree(monkeypatch, game)
    assert eq.tree.merged and eq.tree.n_leaves < folded.build(game, merge=False).n_leaves * 0.6
    for blind, sighted in (("equilibrium", "random"), ("equilibrium", "minimax"), ("random", "equilibrium")):
        records = bots.play_games(bots.load(blind), bots.load(sighted), game, range(200))
        assert all(r.error is None for r in records)
