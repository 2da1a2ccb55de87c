"""Solved strategies as files (rbt_arena.equilibrium.strategies): rounded to strategies, stored
compactly, read back to the same certificate, refused on another tree."""

from __future__ import annotations

import numpy as np
import pytest

from rbt_arena.equilibrium import folded, strategies
from rbt_arena.equilibrium.solver import Solver
from rbt_arena.errors import InvalidValue
from rbt_arena.rules.game import Game

pytestmark = pytest.mark.xdist_group("strategies")  # one worker: the 0x0 solve of the fixture runs once


@pytest.fixture(scope="module")
def solved():
    tree = folded.build(Game(window=(0, 0)))
    solver = Solver(tree, "pcfr+")
    solver.run(target=1e-3, check_every=50)
    return tree, solver


def test_rounded_strategies_are_strategies_and_keep_the_bracket(solved):
    tree, solver = solved
    blind, sighted = strategies.rounded(tree, *solver.averages())
    for player, probs in ((tree.blind, blind), (tree.sighted, sighted)):
        levels = np.rint(probs[1:] * strategies.LEVELS).astype(np.int64)
        assert np.array_equal(levels / strategies.LEVELS, probs[1:])  # multiples of 1/65535
        assert np.all(np.add.reduceat(levels, player.first[:-1] - 1) == strategies.LEVELS)  # each set sums to 1
    lower, upper = strategies.certify(tree, blind, sighted)
    assert lower <= -97 / 113 <= upper and upper - lower <= 2e-3


def test_a_file_reads_back_to_the_same_certificate(tmp_path, solved):
    tree, solver = solved
    blind, sighted = strategies.rounded(tree, *solver.averages())
    strategies.save(tmp_path / "s.npz", tree, blind, sighted, note="pcfr+")
    again = strategies.load(tmp_path / "s.npz", tree)
    assert strategies.certify(tree, *again) == pytest.approx(strategies.certify(tree, blind, sighted), abs=1e-15)
    assert (tmp_path / "s.npz").stat().st_size < 40_000 and not list(tmp_path.glob("*.tmp"))


def test_a_file_is_refused_on_another_tree(tmp_path, solved):
    tree, solver = solved
    strategies.save(tmp_path / "s.npz", tree, *strategies.rounded(tree, *solver.averages()))
    other = folded.build(Game(window=(3, 3)))
    with pytest.raises(InvalidValue, match="not of this tree"):
        strategies.load(tmp_path / "s.npz", other)


def test_the_tree_checksum_counts_the_entries_as_a_set(solved):
    """Reordered entries are the same tree; one payoff changed is another."""
    from dataclasses import replace

    from rbt_arena.equilibrium.strategies import tree_checksum

    tree = solved[0]
    order = np.random.default_rng(0).permutation(tree.n_leaves)
    shuffled = replace(tree, leaf_blind=tree.leaf_blind[order], leaf_sighted=tree.leaf_sighted[order],
                       leaf_value=tree.leaf_value[order])
    assert tree_checksum(shuffled) == tree_checksum(tree)
    value = tree.leaf_value.copy()
    value[np.flatnonzero(value)[0]] *= 0.5
    assert tree_checksum(replace(tree, leaf_value=value)) != tree_checksum(tree)
