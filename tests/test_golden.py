"""Exact numbers against golden values: ``tests/golden/exact.json`` holds what RBT Arena 0.1
computed (exact evaluation of built-in bots in 38 game settings, the optimal solver's values, and
SHA-256 digests of the Q-tables). The numbers must never change. The fast tier checks a sample,
the slow tier every case that 0.1 evaluated in under 1.5 s; the 94 longer ones
(``tests/golden/heavy.txt``, 10 minutes in all) run with ``RBT_GOLDEN_ALL=1``."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import pytest

import bots
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.fully_observable.qvalues import q_table
from rbt_arena.rules.game import Game

GOLDEN = json.loads((Path(__file__).parent / "golden" / "exact.json").read_text())
HEAVY = set((Path(__file__).parent / "golden" / "heavy.txt").read_text().split())
ALL = os.environ.get("RBT_GOLDEN_ALL") == "1"
FAST = {"qmix|random|2x2|False|True", "maxbelief|minimax|1x1|False|True", "minimax|random|0x0|False|True",
        "optimal|random|3x2|False|True", "maxbelief:ties=sample|minimax|3x1|False|True", "qmix|minimax|2x1|True|True",
        "qmix:q=minimax|random|3x3|False|True", "maxbelief|minimax|1x3|False|False"}


def _game(key: str) -> Game:
    _, _, window, rotate, blind_first = key.split("|")
    rows, cols = map(int, window.split("x"))
    return Game((rows, cols), rotate == "True", blind_first == "True")


def _marks(key: str) -> tuple:
    if key in FAST:
        return ()
    if key in HEAVY and not ALL:
        return (pytest.mark.slow, pytest.mark.skip(reason="a long case: RBT_GOLDEN_ALL=1 runs it"))
    return (pytest.mark.slow,)


@pytest.mark.parametrize("key", [pytest.param(k, marks=_marks(k)) for k in sorted(GOLDEN["evaluate"])])
def test_exact_evaluation_is_what_it_was(key):
    blind, sighted = key.split("|")[:2]
    got = evaluate(bots.load(blind), bots.load(sighted), _game(key)).to_dict()
    for name, value in GOLDEN["evaluate"][key].items():
        assert got[name] == pytest.approx(value, abs=1e-12), name


@pytest.mark.parametrize("key", [pytest.param(k, marks=() if k.startswith(("3x2", "3x3")) else pytest.mark.slow)
                                 for k in sorted(GOLDEN["solve"])])
def test_the_optimal_value_is_what_it_was(key):
    window, model = key.split("|")
    rows, cols = map(int, window.split("x"))
    assert Solver(Game((rows, cols)), model).solve(use_cache=False) == pytest.approx(GOLDEN["solve"][key], abs=1e-12)


def test_the_q_tables_are_what_they_were_byte_for_byte():
    for key, digest in GOLDEN["q"].items():
        model, q = key.split("|")
        assert hashlib.sha256(q_table(model, q).tobytes()).hexdigest() == digest, key


def test_the_position_tables_are_what_they_were_byte_for_byte():
    import numpy as np

    from rbt_arena.rules import positions as P

    digest = hashlib.sha256()
    for name in ["X_MASK", "O_MASK", "OUTCOME", "DEPTH", "MOVER", "CELLS", "CHILD", "EMPTY_CELLS"]:
        table = np.ascontiguousarray(getattr(P, name))
        digest.update(name.encode())
        digest.update(str(table.dtype).encode())
        digest.update(table.tobytes())
    digest.update(repr(P.POSITIONS).encode())
    assert digest.hexdigest() == "7c147bb26ee19821652c957fd6f84adcb9ff0fa0a834efc9667f0b32b4e829e2"  # RBT Arena 0.1's
