"""A learned fully observable Q: a small network's Q(s, ·) for the blind seat, evaluated with numpy.

Where exact Q does not exist (beyond 16 cells) the search Q is a depth-2 heuristic; the paper
assumes instead "a policy trained in a simulator". A :class:`QNetwork` is that policy's values: a
multilayer perceptron (ReLU between layers) from the board, the blind seat's marks and the
opponent's as two 0/1 planes of ``cells`` each, to one value per cell (an occupied cell's is the
rule's −1, whatever the network says: the network learns it only approximately). It is trained by
``examples/train_q.py`` (Stable-Baselines3's DQN on the vector env with a window the size of the
board, so the game is fully observable; an occupied cell loses at once, so the network learns −1
there, the paper's convention) and saved as a ``.npz`` of its weights and what it was trained
for: the board, k, the move order and the opponent. Playing it needs numpy only, so a model
runs wherever the bots do; the whole belief's rows are one batch of matrix products.

    >>> import numpy as np
    >>> net = QNetwork(3, 3, 3, "uniform", True, ((np.zeros((18, 9), np.float32), np.full(9, 0.5, np.float32)),))
    >>> net.q_rows([0], [0]).tolist()
    [[0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]]
    >>> net.q_rows([0b1], [0b10]).tolist()  # X in cell 0, O in cell 1: the rule's −1 there
    [[-1.0, -1.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]]

Bots take it as ``q=net:model=PATH`` (``qmix``, ``maxbelief``, ``pomcp:leaf=q``); :func:`parse_q`
reads that value.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import InvalidValue, UnsupportedGame
from rbt_arena.models import SHIPPED, shipped
from rbt_arena.rules.board import MOVER_RETURN
from rbt_arena.rules.enums import Reason
from rbt_arena.rules.kernels import bits
from rbt_arena.rules.positions import MOVER, O_MASK, ONGOING, OUTCOME, X_MASK, X
from rbt_arena.rules.settings import Settings

FORMAT = "rbt-arena q network 1"
"""The ``format`` a saved model's metadata names (a file of another format is refused)."""


@dataclass(frozen=True, eq=False)
class QNetwork:
    """A trained Q network (see the module docstring): ``layers`` are ``(weights, bias)`` pairs,
    ``weights`` of shape ``(inputs, outputs)``; the first takes ``2 * cells`` inputs, the last
    gives ``cells`` outputs."""

    rows: int
    cols: int
    k: int
    opponent: str
    """The opponent model it was trained against (``random``: the uniform model, or ``minimax``)."""
    blind_first: bool
    layers: tuple[tuple[np.ndarray, np.ndarray], ...]
    gamma: float = 1.0
    """The discount it was trained with (1: the game's expected return; below 1, a win sooner is
    worth more, and a move onto an occupied cell is still −1)."""

    @property
    def cells(self) -> int:
        return self.rows * self.cols

    def features(self, blind: Any, sighted: Any) -> np.ndarray:
        """The network's input for boards ``(blind[i], sighted[i])``: each seat's 0/1 plane."""
        n = self.cells
        return np.concatenate([bits(blind, n), bits(sighted, n)], axis=-1).astype(np.float32)

    def q_rows(self, blind: Any, sighted: Any) -> np.ndarray:
        """The blind seat's Q row at each board (the blind seat to move), one row per board: the
        network's values, and −1 on the occupied cells, where the rule, not the network, says what
        a move is worth."""
        x = features = self.features(np.atleast_1d(np.asarray(blind, dtype=np.uint64)),
                                     np.atleast_1d(np.asarray(sighted, dtype=np.uint64)))
        for i, (w, b) in enumerate(self.layers):
            x = x @ w + b
            if i < len(self.layers) - 1:
                np.maximum(x, 0.0, out=x)
        n = self.cells
        return np.where(features[:, :n] + features[:, n:] > 0, MOVER_RETURN[Reason.ILLEGAL], x.astype(np.float64))

    def describe(self) -> str:
        order = "" if self.blind_first else ", sighted first"
        discount = "" if self.gamma == 1.0 else f", discounted {self.gamma:g}"
        return f"a Q network for {self.rows}x{self.cols} k={self.k} against {self.opponent}{order}{discount}"

    def save(self, path: str | Path) -> None:
        """Write the model as ``.npz``: ``w0, b0, w1, ...`` and its metadata as JSON."""
        meta = {"format": FORMAT, "rows": self.rows, "cols": self.cols, "k": self.k, "opponent": self.opponent,
                "blind_first": self.blind_first, "layers": len(self.layers), "gamma": self.gamma}
        arrays: dict[str, Any] = {f"{kind}{i}": a for i, (w, b) in enumerate(self.layers)
                                  for kind, a in (("w", w), ("b", b))}
        arrays["meta"] = np.array(json.dumps(meta))
        np.savez_compressed(path, **arrays)


def load(path: str | Path) -> QNetwork:
    """The model saved at ``path`` (read once per process); a clear error if it is not one. A
    path ``models/<file>`` that is not a file here names the shipped model of that name
    (:func:`rbt_arena.models.shipped`)."""
    return _load(str(shipped(path).resolve()))


@memo.function("Q networks")
def _load(path: str) -> QNetwork:
    if not Path(path).is_file():
        raise InvalidValue(f"no Q network at {path}: train one with examples/train_q.py")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != FORMAT:
                raise InvalidValue(f"{path} is not an RBT Arena Q network (format {meta.get('format')!r})")
            layers = tuple((data[f"w{i}"].astype(np.float32), data[f"b{i}"].astype(np.float32))
                           for i in range(meta["layers"]))
    except (OSError, ValueError, KeyError) as exc:
        if isinstance(exc, InvalidValue):
            raise
        raise InvalidValue(f"{path} is not a readable Q network: {exc}") from None
    net = QNetwork(meta["rows"], meta["cols"], meta["k"], meta["opponent"], meta["blind_first"], layers,
                   float(meta.get("gamma", 1.0)))  # models saved before the discount was recorded: 1
    if layers[0][0].shape[0] != 2 * net.cells or layers[-1][0].shape[1] != net.cells:
        raise InvalidValue(f"{path}: its layers do not fit a {net.rows}x{net.cols} board")
    return net


def fitted(path: str, game: Settings) -> QNetwork:
    """The model at ``path``, if it was trained for ``game``'s board, k and move order; else an
    error that names both."""
    net = load(path)
    if (net.rows, net.cols, net.k, net.blind_first) != (game.rows, game.cols, game.k, game.blind_first):
        order = "" if game.blind_first else ", sighted first"
        raise UnsupportedGame(f"{path} is {net.describe()}; this game is {game.rows}x{game.cols} k={game.k}{order}")
    return net


@memo.function("Q network tables")
def table(path: str) -> np.ndarray:
    """A 3x3 model's ``Q[i, a]`` for the mover of every position ``i`` (rows of finished
    positions 0), as :func:`rbt_arena.fully_observable.qvalues.q_table` has it; read-only."""
    net = load(path)
    if (net.rows, net.cols, net.k) != (3, 3, 3):
        raise UnsupportedGame(f"{path} is {net.describe()}, not a 3x3 one")
    own, other = np.where(MOVER == X, X_MASK, O_MASK), np.where(MOVER == X, O_MASK, X_MASK)
    q = np.where((OUTCOME == ONGOING)[:, None], net.q_rows(own, other), 0.0)
    q.flags.writeable = False
    return q


def parse_q(q: str) -> str | None:
    """The model path of a ``q=net:model=PATH`` value, None for the engines' ``expectimax`` and
    ``minimax``; an error naming the problem otherwise."""
    if not isinstance(q, str) or not q.startswith("net"):
        return None
    head, _, path = q.partition(":model=")
    if head != "net" or not path:
        raise InvalidValue(f"a learned Q is q=net:model=PATH, got q={q!r}")
    return path


__all__ = ["FORMAT", "SHIPPED", "QNetwork", "fitted", "load", "parse_q", "table"]
