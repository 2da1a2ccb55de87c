"""The scalable equilibrium solver: CFR+, Discounted CFR or Predictive CFR+ on compiled passes
over a (folded) sequence form, on both cores, with checkpoints.

- **CFR+** (Tammelin 2014; the solution of heads-up limit hold'em, Bowling et al. 2015): regrets
  floored at 0, alternating updates, the average weighted by the iteration.
- **DCFR** (Brown and Sandholm 2019), α = 1.5, β = 0, γ = 2: positive regrets discounted by
  t^α / (t^α + 1), negative ones by t^β / (t^β + 1) = 1/2, the average weighted by t^γ.
- **PCFR+** (Farina, Kroer and Sandholm 2021): CFR+'s regrets, each strategy matched to the
  regrets plus the last iteration's instantaneous ones (the prediction), the average weighted
  by t².

Every iteration is one pass over the terminal entries per seat (split between two threads, which
run the compiled kernels of :mod:`rbt_arena.equilibrium.cfr_kernels` without the GIL) and two
passes over the seat's information sets. The state (regrets, predictions, strategies, averages,
iteration) is all there is, so a solve saved with :meth:`Solver.save` and resumed with
:meth:`Solver.load` continues exactly as an uninterrupted one (the tests compare them).

The averages are certified as :mod:`rbt_arena.equilibrium.solve` certifies the LP: each seat's
average is scored by an exact best response (:func:`rbt_arena.equilibrium.plans.best_response_value`),
so ``lower <= V <= upper`` whatever the solver did.

    >>> from rbt_arena.rules.game import Game
    >>> from rbt_arena.equilibrium import folded
    >>> solver = Solver(folded.build(Game(window=(3, 3))), "dcfr")
    >>> lower, upper = solver.run(target=1e-2)
    >>> lower <= 0.0 <= upper and upper - lower <= 1e-2   # tic-tac-toe is worth 0
    True
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rbt_arena.equilibrium import cfr_kernels as kernels
from rbt_arena.equilibrium.plans import best_response_value
from rbt_arena.equilibrium.sequence_form import GameTree, Player
from rbt_arena.errors import InvalidValue


@dataclass(frozen=True)
class Method:
    """A CFR variant: its name and how results name it (``label``), regret discounts (``alpha``,
    ``beta``: None for none), whether regrets are floored at 0, whether strategies use the
    prediction, and the averaging exponent ``gamma``."""

    name: str
    label: str
    alpha: float | None
    beta: float | None
    floor: bool
    predict: bool
    gamma: float


METHODS = {
    "cfr+": Method("cfr+", "CFR+", None, None, True, False, 1.0),
    "dcfr": Method("dcfr", "DCFR", 1.5, 0.0, False, False, 2.0),
    "pcfr+": Method("pcfr+", "PCFR+", None, None, True, True, 2.0),
}
"""The solver's methods by name."""


class _Seat:
    """One seat's arrays: the tree's (``first``, ``parent``) and the solver's state."""

    def __init__(self, player: Player) -> None:
        self.first = player.first.astype(np.int64)
        self.parent = player.parent.astype(np.int64)
        n = player.n_sequences
        self.regret, self.last = np.zeros(n), np.zeros(n)
        self.probs, self.plan, self.average = np.zeros(n), np.zeros(n), np.zeros(n)
        kernels.strategy(self.first, self.parent, self.regret, self.last, False, self.probs, self.plan)

    STATE = ("regret", "last", "probs", "plan", "average")


class Solver:
    """A solve of ``tree`` by ``method`` (a name of :data:`METHODS`) on ``threads`` threads."""

    def __init__(self, tree: GameTree, method: str = "dcfr", threads: int = 2) -> None:
        if method not in METHODS:
            raise InvalidValue(f"unknown method {method!r}; the methods are {', '.join(METHODS)}")
        self.tree, self.method = tree, METHODS[method]
        self.blind, self.sighted = _Seat(tree.blind), _Seat(tree.sighted)
        # the folded tree's entries are int32 already: no copy of its largest arrays
        self.leaf_blind = tree.leaf_blind.astype(np.int32 if tree.blind.n_sequences < 2**31 else np.int64, copy=False)
        self.leaf_sighted = tree.leaf_sighted.astype(np.int32 if tree.sighted.n_sequences < 2**31 else np.int64,
                                                     copy=False)
        self.leaf_value = tree.leaf_value
        self.iterations, self.weight, self.seconds = 0, 0.0, 0.0
        self.threads = max(1, threads)
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None

    # --- iterations ---------------------------------------------------------------------------

    def _values(self, seat: _Seat, mine: np.ndarray, theirs: np.ndarray, other: _Seat, sign: float) -> np.ndarray:
        """Each of ``seat``'s sequences' value from the entries right below it, against the other
        seat's current plan: the entries split in equal parts, one per thread, then added."""
        n, parts = len(self.leaf_value), self.threads
        bounds = [n * k // parts for k in range(parts + 1)]
        outs = [np.zeros(len(seat.regret)) for _ in range(parts)]
        jobs = [(mine, theirs, self.leaf_value, other.plan, outs[k], bounds[k], bounds[k + 1], sign)
                for k in range(parts)]
        if self._pool is None:
            kernels.leaf_values(*jobs[0])
        else:
            list(self._pool.map(lambda job: kernels.leaf_values(*job), jobs))
        total = outs[0]
        for out in outs[1:]:
            total += out
        return total

    def _update(self, seat: _Seat, value: np.ndarray, t: int) -> None:
        m = self.method
        positive = 1.0 if m.alpha is None else t**m.alpha / (t**m.alpha + 1)
        negative = 1.0 if m.beta is None else t**m.beta / (t**m.beta + 1)
        kernels.regrets(seat.first, seat.parent, seat.probs, value, seat.regret, seat.last, positive, negative,
                        m.floor)
        kernels.strategy(seat.first, seat.parent, seat.regret, seat.last, m.predict, seat.probs, seat.plan)
        kernels.accumulate(seat.average, seat.plan, 1.0, float(t) ** m.gamma)

    def step(self, iterations: int = 1) -> None:
        """Run ``iterations`` iterations (alternating: the sighted seat answers the blind seat's new
        strategy)."""
        start = time.perf_counter()
        for _ in range(iterations):
            t = self.iterations + 1
            self._update(self.blind, self._values(self.blind, self.leaf_blind, self.leaf_sighted, self.sighted, 1.0), t)
            self._update(self.sighted, self._values(self.sighted, self.leaf_sighted, self.leaf_blind, self.blind, -1.0),
                         t)
            self.iterations, self.weight = t, self.weight + float(t) ** self.method.gamma
        self.seconds += time.perf_counter() - start

    # --- results --------------------------------------------------------------------------------

    def averages(self) -> tuple[np.ndarray, np.ndarray]:
        """Both seats' average realization plans."""
        w = self.weight or 1.0
        return self.blind.average / w, self.sighted.average / w

    def bracket(self) -> tuple[float, float]:
        """The certified bracket of the averages: each one's value against its exact best response."""
        blind, sighted = self.averages()
        return (best_response_value(self.tree, blind_plan=blind), best_response_value(self.tree, sighted_plan=sighted))

    def run(self, target: float = 1e-3, check_every: int = 50, max_iterations: int | None = None,
            max_seconds: float | None = None, on_check: Callable[[Solver, float, float], None] | None = None,
            checkpoint: str | os.PathLike | None = None, save_every: float = 300.0) -> tuple[float, float]:
        """Iterate until the certified gap is at most ``target`` (checked every ``check_every``
        iterations), or ``max_iterations`` in all or ``max_seconds`` more pass; save to
        ``checkpoint`` at the first check after each ``save_every`` seconds, and at the end.
        Returns the last bracket."""
        start = saved = time.perf_counter()
        lower, upper, unsaved = -np.inf, np.inf, False
        while True:
            todo = check_every if max_iterations is None else min(check_every, max_iterations - self.iterations)
            if todo <= 0:
                break
            self.step(todo)
            lower, upper = self.bracket()
            if on_check:
                on_check(self, lower, upper)
            done = upper - lower <= target or (max_seconds is not None and time.perf_counter() - start > max_seconds)
            unsaved = True
            if checkpoint is not None and (done or time.perf_counter() - saved >= save_every):
                self.save(checkpoint)
                saved, unsaved = time.perf_counter(), False
            if done:
                break
        if checkpoint is not None and unsaved:
            self.save(checkpoint)
        return lower, upper

    # --- checkpoints ------------------------------------------------------------------------------

    def fingerprint(self) -> str:
        """A checksum of the tree and the method: a checkpoint resumes only the solve it was saved from."""
        h = hashlib.sha256(f"{self.tree.game.to_text()} {self.method.name}".encode())
        for array in (self.tree.blind.first, self.tree.blind.parent, self.tree.sighted.first, self.tree.sighted.parent,
                      self.leaf_blind, self.leaf_sighted, self.leaf_value):
            h.update(np.ascontiguousarray(array).data)
        return h.hexdigest()

    def save(self, path: str | os.PathLike) -> None:
        """Write the whole state to ``path`` (an ``.npz``), atomically: a solve stopped at any
        moment resumes from its last checkpoint."""
        path = Path(path)
        seats = (("blind", self.blind), ("sighted", self.sighted))
        arrays = {f"{name}_{key}": getattr(seat, key) for name, seat in seats for key in _Seat.STATE}
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, fingerprint=np.array(self.fingerprint()), iterations=np.array(self.iterations),
                         weight=np.array(self.weight), seconds=np.array(self.seconds), **arrays)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    @classmethod
    def load(cls, tree: GameTree, path: str | os.PathLike, method: str = "dcfr", threads: int = 2) -> Solver:
        """The solve saved at ``path``, continued on ``tree`` (the same tree and method, or
        :class:`InvalidValue` naming the mismatch)."""
        solver = cls(tree, method, threads)
        with np.load(path) as saved:
            if str(saved["fingerprint"]) != solver.fingerprint():
                raise InvalidValue(f"{path} is a checkpoint of another tree or method, not {tree.game.describe()} "
                                   f"by {method}")
            for name, seat in (("blind", solver.blind), ("sighted", solver.sighted)):
                for key in _Seat.STATE:
                    getattr(seat, key)[:] = saved[f"{name}_{key}"]
            solver.iterations, solver.weight = int(saved["iterations"]), float(saved["weight"])
            solver.seconds = float(saved["seconds"])
        return solver


__all__ = ["METHODS", "Method", "Solver"]
