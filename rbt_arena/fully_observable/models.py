"""The opponent models of the engines beyond the 3x3 board, as one value: a kind and its epsilon.

On the 3x3 board a model is a table of every position (:mod:`rbt_arena.fully_observable.opponents`,
any sighted bot); beyond it, the exact tables and the search compute the model as they go, and
know three: ``uniform`` (a uniform empty cell), ``minimax`` (uniform over the negamax-best
cells) and ``epsilon:<e>`` (minimax with probability ``1 - e``, uniform with ``e``). A name is
parsed once into an :class:`OpponentModel`, whose kind the compiled kernels take as an int.

    >>> OpponentModel.parse("epsilon:0.1")
    OpponentModel(kind=<ModelKind.EPSILON: 2>, epsilon=0.1)
    >>> OpponentModel.parse("minimax").name
    'minimax'
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from rbt_arena.errors import InvalidValue


class ModelKind(IntEnum):
    """An opponent model's kind; the kernels branch on its value."""

    UNIFORM = 0
    MINIMAX = 1
    EPSILON = 2


@dataclass(frozen=True)
class OpponentModel:
    """An opponent model of the engines beyond 3x3: its kind, and ``epsilon`` for ``EPSILON``."""

    kind: ModelKind
    epsilon: float = 0.0

    @classmethod
    def parse(cls, name: OpponentModel | str, what: str = "an engine beyond the 3x3 board") -> OpponentModel:
        """The model of a canonical name (``uniform``, ``minimax``, ``epsilon:<e>``); any other is
        refused, saying that ``what`` takes only these."""
        if isinstance(name, OpponentModel):
            return name
        if name in ("uniform", "minimax"):
            return cls(ModelKind.UNIFORM if name == "uniform" else ModelKind.MINIMAX)
        if isinstance(name, str) and name.startswith("epsilon:"):
            try:
                return cls(ModelKind.EPSILON, float(name.split(":", 1)[1]))
            except ValueError:
                pass
        raise InvalidValue(f"{what} takes the opponent models uniform, minimax and epsilon:<e>, not {name!r}")

    @property
    def name(self) -> str:
        """The canonical name: ``uniform``, ``minimax`` or ``epsilon:<e>``."""
        return f"epsilon:{self.epsilon:g}" if self.kind is ModelKind.EPSILON else self.kind.name.lower()


__all__ = ["ModelKind", "OpponentModel"]
