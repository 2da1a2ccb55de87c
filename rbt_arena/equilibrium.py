"""The game's equilibrium: both seats' optimal strategies and the value V, from the sequence form.

RBT is a finite two-player zero-sum game with perfect recall, so its value V and a pair of
optimal (equilibrium) strategies are the solution of one linear program over realization plans
(Koller, Megiddo and von Stengel): the blind seat maximises ``min over sighted y of x @ A @ y``,

    maximise q[0]  subject to  F.T @ q <= A.T @ x,  E @ x = e,  x >= 0,

and the sighted seat's plan is that program's dual. :func:`solve` builds the tree
(:class:`~rbt_arena.game_tree.GameTree`), solves the program with HiGHS (scipy; ``pip install -e
".[equilibrium]"``) and *certifies* the result: it computes each seat's exact best response to the
other's strategy by backward induction over the tree, so

    lower = the blind strategy's value against its best response  <=  V  <=  upper = the
            sighted strategy's value against its best response,

and ``upper - lower`` is the pair's exploitability, whatever the solver's tolerances were.

    >>> eq = solve(Game(window=(3, 3)))            # the whole board in view: tic-tac-toe
    >>> eq.lower, eq.upper
    (0.0, 0.0)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from rbt_arena.errors import NotEvaluable
from rbt_arena.game import Game
from rbt_arena.game_tree import MAX_LEAVES, GameTree, Player

INSTALL = 'pip install -e ".[equilibrium]"'
METHOD = "highs-ipm"
"""scipy's linprog method: the interior-point method, twice as fast as dual simplex on the 0x0 window (45 s
vs 89 s) and 107 s on the 3x2 window, sighted first."""


@dataclass(frozen=True)
class Equilibrium:
    """Both seats' strategies as behaviour probabilities per sequence (``blind[s]`` is the
    probability of sequence ``s``'s action at its information set), with the certified bracket
    ``lower <= V <= upper`` and the seconds the solve took."""

    tree: GameTree
    blind: np.ndarray
    sighted: np.ndarray
    lower: float
    upper: float
    seconds: float

    @property
    def exploitability(self) -> float:
        """``upper - lower``: what the two best responses gain over the pair, together."""
        return self.upper - self.lower


def constraints(player: Player):  # -> scipy.sparse.csr_array
    """``E`` of the sequence form: ``E @ x = e`` says ``x`` is a realization plan of ``player``."""
    from scipy import sparse

    n = player.n_infosets
    rows = np.concatenate([[0], np.arange(1, n + 1), np.repeat(np.arange(1, n + 1), np.diff(player.first))])
    cols = np.concatenate([[0], player.parent, np.arange(1, player.n_sequences)])
    vals = np.concatenate([[1.0], -np.ones(n), np.ones(player.n_sequences - 1)])
    return sparse.csr_array((vals, (rows, cols)), shape=(n + 1, player.n_sequences))


def behaviour(player: Player, plan: np.ndarray) -> np.ndarray:
    """A realization plan as probabilities per sequence (uniform where the seat never arrives).
    Entry 0 (the empty sequence) is 1."""
    plan = np.maximum(plan, 0.0)
    per_set = np.repeat(np.arange(player.n_infosets), np.diff(player.first))
    total = np.add.reduceat(plan[1:], player.first[:-1] - 1) if player.n_infosets else np.zeros(0)
    width = np.diff(player.first)
    probs = np.where(total[per_set] > 0, plan[1:] / np.where(total > 0, total, 1.0)[per_set], 1.0 / width[per_set])
    return np.concatenate([[1.0], probs])


def realization(player: Player, probs: np.ndarray) -> np.ndarray:
    """Behaviour probabilities per sequence as a realization plan (the product along each path)."""
    plan = np.ones(player.n_sequences)
    per_set = np.repeat(np.arange(player.n_infosets), np.diff(player.first))
    for depth in range(int(player.depth.max()) + 1 if player.n_infosets else 0):
        at = np.flatnonzero(player.depth[per_set] == depth) + 1  # sequences whose set is at this depth
        plan[at] = plan[player.parent[per_set[at - 1]]] * probs[at]
    return plan


def sighted_behaviour(tree: GameTree, table: np.ndarray) -> np.ndarray:
    """A board-based sighted policy (``table[position, cell]``, see
    :func:`rbt_arena.opponents.policy_table`) as behaviour probabilities per sighted sequence."""
    sighted = tree.sighted
    per_set = np.repeat(np.arange(sighted.n_infosets), np.diff(sighted.first))
    return np.concatenate([[1.0], table[sighted.position[per_set], sighted.action]])


def best_response_value(tree: GameTree, blind_plan: np.ndarray | None = None,
                        sighted_plan: np.ndarray | None = None) -> float:
    """The blind seat's expected return when exactly one seat's realization plan is given and the
    other seat best-responds to it, by backward induction over that other seat's sequences."""
    if (blind_plan is None) == (sighted_plan is None):
        raise ValueError("give exactly one seat's plan")
    responder = tree.sighted if blind_plan is not None else tree.blind
    if blind_plan is not None:
        weight, at, into = blind_plan[tree.leaf_blind], tree.leaf_sighted, tree.sighted.n_sequences
    else:
        weight, at, into = sighted_plan[tree.leaf_sighted], tree.leaf_blind, tree.blind.n_sequences  # type: ignore[index]
    value = np.bincount(at, weights=weight * tree.leaf_value, minlength=into)
    pick = np.minimum.reduceat if blind_plan is not None else np.maximum.reduceat
    for depth in range(int(responder.depth.max()), -1, -1) if responder.n_infosets else ():
        sets = np.flatnonzero(responder.depth == depth)
        # an information set's sequences are contiguous: one reduceat over its slice of values
        starts, ends = responder.first[sets], responder.first[sets + 1]
        slices = np.concatenate([np.arange(s, e) for s, e in zip(starts, ends)]) if len(sets) else np.zeros(0, int)
        local = np.concatenate([[0], np.cumsum(ends - starts)[:-1]])
        best = pick(value[slices], local)
        np.add.at(value, responder.parent[sets], best)
    return float(value[0])


_SOLVED: dict[Game, Equilibrium] = {}
_CACHE_META = "equilibrium v1"


def equilibrium_for(game: Game, use_cache: bool = True) -> Equilibrium:
    """The process's equilibrium of ``game``: solved once, and kept in the solver's disk cache
    (:mod:`rbt_arena.cache`) so that later processes only rebuild the tree (0.3–3 s)."""
    found = _SOLVED.get(game)
    if found is not None:
        return found
    from rbt_arena import cache

    name = (f"equilibrium-{game.window[0]}x{game.window[1]}{'-rotate' if game.rotate else ''}"
            f"-{'blind' if game.blind_first else 'sighted'}first.npz")
    meta = f"{_CACHE_META} {game.to_text()}"
    arrays = cache.load(name, meta) if use_cache else None
    if arrays is not None:
        start = time.perf_counter()
        tree = GameTree.build(game)
        if len(arrays["blind"]) == tree.blind.n_sequences and len(arrays["sighted"]) == tree.sighted.n_sequences:
            lower, upper = (float(v) for v in arrays["bracket"])
            found = Equilibrium(tree, arrays["blind"], arrays["sighted"], lower, upper, time.perf_counter() - start)
    if found is None:
        if use_cache:
            cache.check_writable()  # before the work, not after it
        found = solve(game)
        if use_cache:
            cache.save(name, meta, {"blind": found.blind, "sighted": found.sighted,
                                    "bracket": np.array([found.lower, found.upper])})
    _SOLVED[game] = found
    return found


def solve(game: Game, max_leaves: int = MAX_LEAVES) -> Equilibrium:
    """Solve ``game``'s sequence-form program and certify it (see the module docstring).
    :class:`NotEvaluable` if the tree is too large or scipy is missing."""
    try:
        from scipy import sparse
        from scipy.optimize import linprog
    except ImportError:
        raise NotEvaluable(f"the equilibrium solver needs scipy: {INSTALL}") from None
    start = time.perf_counter()
    tree = GameTree.build(game, max_leaves)
    blind, sighted = tree.blind, tree.sighted
    E, F = constraints(blind), constraints(sighted)
    nb, nq = blind.n_sequences, F.shape[0]
    objective = np.zeros(nb + nq)
    objective[nb] = -1.0  # linprog minimises: -q[0]
    upper_rows = sparse.hstack([-tree.payoff().T, F.T], format="csr")
    equal_rows = sparse.hstack([E, sparse.csr_array((E.shape[0], nq))], format="csr")
    e = np.zeros(E.shape[0])
    e[0] = 1.0
    result = linprog(objective, A_ub=upper_rows, b_ub=np.zeros(upper_rows.shape[0]), A_eq=equal_rows, b_eq=e,
                     bounds=[(0, None)] * nb + [(None, None)] * nq, method=METHOD)
    if result.status != 0:
        raise NotEvaluable(f"the equilibrium solver failed on {game.describe()}: {result.message}")
    x = behaviour(blind, result.x[:nb])
    y = behaviour(sighted, -result.ineqlin.marginals)  # the dual of F.T q <= A.T x is the sighted plan
    lower = best_response_value(tree, blind_plan=realization(blind, x))
    upper = best_response_value(tree, sighted_plan=realization(sighted, y))
    return Equilibrium(tree, x, y, lower, upper, time.perf_counter() - start)


__all__ = ["INSTALL", "METHOD", "Equilibrium", "behaviour", "best_response_value", "constraints", "equilibrium_for",
           "realization", "sighted_behaviour", "solve"]
