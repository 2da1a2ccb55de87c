"""The models that come with RBT Arena, in the wheel as in a clone, and how a spec names them.

    >>> shipped("models/q_3x3_k3.npz").name
    'q_3x3_k3.npz'

``q_<R>x<C>_k<k>.npz`` are learned fully observable Q networks (``q=net:model=PATH``,
:mod:`rbt_arena.fully_observable.network`; trained by ``examples/train_q.py``), and
``ppo_blind_<window>.zip`` MaskablePPO policies for the blind seat of each paper window
(``ppo:model=PATH``, :mod:`bots.adapters.ppo`; trained by ``examples/train_ppo.py``). A path
``models/<file>`` that is not a file where the command runs names the shipped model of that
name, so ``ppo:model=models/ppo_blind_2x2.zip`` works from any folder.
"""

from __future__ import annotations

from pathlib import Path

SHIPPED = Path(__file__).resolve().parent
"""The folder of the shipped models (``rbt_arena/models``)."""


def shipped(path: str | Path) -> Path:
    """``path`` itself if it is a file; else, for ``models/<file>``, the shipped model of that name
    if there is one; else ``path`` unchanged (the caller says that nothing is there)."""
    where = Path(path)
    if not where.is_file() and where.parts[:1] == ("models",) and (SHIPPED / Path(*where.parts[1:])).is_file():
        return SHIPPED / Path(*where.parts[1:])
    return where


__all__ = ["SHIPPED", "shipped"]
