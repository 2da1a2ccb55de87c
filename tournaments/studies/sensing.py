"""What is choosing where to look worth? The study behind ``rbt sensing``.

For every window of the paper, the blind seat's exact expected return (win +1, draw 0, loss −1)
against ``random``, ``minimax`` and the sighted best response to it (the adversary that knows the
bot), in six columns:

- ``qmix, random windows``: the paper's game, the window drawn;
- ``qmix:sense=random``, ``…=entropy``, ``…=voi``: chosen sensing, the Q-mixture looking at random,
  where the window's outcome is least predictable, or where the expected Q-mixture value after it
  is largest (:mod:`rbt_arena.belief.sensing`);
- ``optimal, random windows`` and ``optimal, chosen``: the Bayes-optimal blind seat against the
  uniform opponent model, without and with the choice.

Every number is exact (:func:`rbt_arena.exact.evaluation.evaluate`,
:func:`rbt_arena.exact.best_response.exploit`). The answers:

- **worth** of choosing = ``optimal, chosen`` − ``optimal, random windows`` against ``random``
  (the opponent the optimal seat is optimal against: elsewhere the difference is not a worth);
- a rule's **gain** = ``qmix:sense=RULE`` − ``qmix:sense=random``, against each opponent;
- against ``random``, the share of the Q-mixture's room that a rule recovers: its gain ÷
  (``optimal, chosen`` − ``qmix:sense=random``), between 0 and 1 since no rule beats the optimum.

``qmix:sense=random`` must equal ``qmix, random windows`` to the last digit (the equivalence the
tests check): chosen sensing at random is the paper's game.

**Both seats blind** (``both_blind``, :func:`run_both_blind`): the same Q-mixture columns (the
sense rules' bots; the random-sensing one equals the random-window one, as above) in the first
seat against a blind ``random``, ``minimax`` or ``qmix`` second seat, which looks at random.
Each value is exact (:func:`rbt_arena.exact.both_blind.evaluate_pair`) where the two bots' joint
information states stay within ``limit``; elsewhere it is the mean of ``games`` played games on
seeds ``game_seed(seed, i)``, with its 95 % interval. There is no optimal column: no solver of
the both-blind game is implemented.

    >>> [c.label for c in COLUMNS][:2]
    ['qmix, random windows', 'qmix:sense=random']
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import bots
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.best_response import exploit
from rbt_arena.exact.both_blind import evaluate_pair
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game, Sensing, size_text
from tournaments.running.match import match

WINDOWS = ((1, 1), (2, 1), (2, 2), (3, 1), (3, 2))
"""The paper's windows."""
OPPONENTS = ("random", "minimax", "best response")
"""The sighted seats: two bots and the exact best response to each blind column."""


@dataclass(frozen=True)
class Column:
    """A blind seat of the table: its label, its bot and the game's sensing."""

    label: str
    spec: str
    sensing: Sensing


COLUMNS = (
    Column("qmix, random windows", "qmix", Sensing.RANDOM),
    Column("qmix:sense=random", "qmix:sense=random", Sensing.CHOSEN),
    Column("qmix:sense=entropy", "qmix:sense=entropy", Sensing.CHOSEN),
    Column("qmix:sense=voi", "qmix:sense=voi", Sensing.CHOSEN),
    Column("optimal, random windows", "optimal", Sensing.RANDOM),
    Column("optimal, chosen", "optimal", Sensing.CHOSEN),
)
RULES = ("entropy", "voi")


@dataclass(frozen=True)
class Row:
    """The blind seat's exact expected return in each column, for one window and opponent."""

    window: str
    opponent: str
    values: tuple[float, ...]
    """One per :data:`COLUMNS` entry, in order."""

    def value(self, label: str) -> float:
        return self.values[[c.label for c in COLUMNS].index(label)]

    def to_dict(self) -> dict[str, Any]:
        return {"window": self.window, "opponent": self.opponent,
                **{c.label: v for c, v in zip(COLUMNS, self.values)}}


@dataclass(frozen=True)
class Answer:
    """What choosing is worth for one window and opponent, and what each rule recovers."""

    window: str
    opponent: str
    worth: float | None
    """``optimal, chosen`` − ``optimal, random windows``; None but against ``random``."""
    gains: dict[str, float]
    shares: dict[str, float | None]
    """gain ÷ (``optimal, chosen`` − ``qmix:sense=random``); None but against ``random``, or where
    that room is 0 (within 1e-9)."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def value(column: Column, window: tuple[int, int], opponent: str) -> float:
    """The blind seat's exact expected return in ``column`` against ``opponent``."""
    game = Game(window=window, sensing=column.sensing)
    blind = as_blind_policy(bots.load(column.spec), game)
    if opponent == "best response":
        return exploit(blind, game).expected_return
    return evaluate(blind, bots.load(opponent), game).expected_return


def run(windows: Sequence[tuple[int, int]] = WINDOWS, opponents: Sequence[str] = OPPONENTS,
        on_step: Callable[[str], None] | None = None) -> list[Row]:
    """Every row of the study (a window's optimal solves are cached on disk, as ``rbt solve``'s)."""
    rows = []
    for window in windows:
        for opponent in opponents:
            if on_step:
                on_step(f"window {size_text(window)} against {opponent}")
            rows.append(Row(size_text(window), opponent, tuple(value(c, window, opponent) for c in COLUMNS)))
    return rows


def answers(rows: Sequence[Row]) -> list[Answer]:
    out = []
    for r in rows:
        gains = {rule: r.value(f"qmix:sense={rule}") - r.value("qmix:sense=random") for rule in RULES}
        if r.opponent != "random":
            out.append(Answer(r.window, r.opponent, None, gains, dict.fromkeys(RULES)))
            continue
        worth = r.value("optimal, chosen") - r.value("optimal, random windows")
        room = r.value("optimal, chosen") - r.value("qmix:sense=random")
        shares = {rule: None if room < 1e-9 else g / room for rule, g in gains.items()}
        out.append(Answer(r.window, r.opponent, worth, gains, shares))
    return out


def table(rows: Sequence[Row]) -> list[list[str]]:
    """The study's table, a header row first (values to 4 decimals, signed)."""
    out = [["window", "against", *(c.label for c in COLUMNS)]]
    out += [[r.window, r.opponent, *(f"{v:+.4f}" for v in r.values)] for r in rows]
    return out


def answer_table(found: Sequence[Answer]) -> list[list[str]]:
    """Worth of choosing and each rule's gain (against ``random``, its share of the Q-mixture's
    room), a header row first."""
    def share(s: float | None) -> str:
        return "" if s is None else f" ({s:.0%})"

    out = [["window", "against", "worth of choosing (optimal)",
            *(f"qmix gain, sense={rule} (share of its room)" for rule in RULES)]]
    out += [[a.window, a.opponent, "" if a.worth is None else f"{a.worth:+.4f}",
             *(f"{a.gains[rule]:+.4f}{share(a.shares[rule])}" for rule in RULES)] for a in found]
    return out


BOTH_COLUMNS = (COLUMNS[0], COLUMNS[2], COLUMNS[3])
"""The Q-mixture's columns in the both-blind table."""
BOTH_OPPONENTS = ("random", "minimax", "qmix")
"""The blind second seats of the both-blind table."""
LIMIT = 150_000
"""The most joint information states an exact both-blind value may take."""
GAMES = 2000
"""Games per Monte Carlo both-blind value."""


@dataclass(frozen=True)
class Cell:
    """A both-blind value: exact (``ci95`` None) or a Monte Carlo mean and its 95 % half-width."""

    value: float
    ci95: float | None = None

    def text(self) -> str:
        return f"{self.value:+.4f}" if self.ci95 is None else f"{self.value:+.3f} ± {self.ci95:.3f}"


@dataclass(frozen=True)
class BothRow:
    """The first seat's expected return in each :data:`BOTH_COLUMNS` entry, for one window and
    blind second seat."""

    window: str
    opponent: str
    cells: tuple[Cell, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"window": self.window, "opponent": self.opponent,
                **{c.label: asdict(cell) for c, cell in zip(BOTH_COLUMNS, self.cells)}}


def both_blind_cell(column: Column, window: tuple[int, int], opponent: str, games: int = GAMES, seed: int = 0,
                    limit: int = LIMIT) -> Cell:
    """The first seat's expected return in ``column`` against the blind ``opponent``: exact if it
    fits in ``limit`` joint information states, else over ``games`` played games."""
    game = Game(window=window, sensing=column.sensing, both_blind=True)
    try:
        first, second = as_blind_policy(bots.load(column.spec), game), as_blind_policy(bots.load(opponent), game)
        return Cell(evaluate_pair(first, second, game, limit).expected_return)
    except NotEvaluable:
        result = match(column.spec, opponent, game, games, seed)
        return Cell(result.expected_return, result.ci95)


def run_both_blind(windows: Sequence[tuple[int, int]] = WINDOWS, opponents: Sequence[str] = BOTH_OPPONENTS,
                   games: int = GAMES, seed: int = 0, limit: int = LIMIT,
                   on_step: Callable[[str], None] | None = None) -> list[BothRow]:
    """Every row of the both-blind table."""
    rows = []
    for window in windows:
        for opponent in opponents:
            if on_step:
                on_step(f"both blind, window {size_text(window)} against {opponent}")
            rows.append(BothRow(size_text(window), opponent,
                                tuple(both_blind_cell(c, window, opponent, games, seed, limit) for c in BOTH_COLUMNS)))
    return rows


def both_table(rows: Sequence[BothRow]) -> list[list[str]]:
    """The both-blind table, a header row first (exact values to 4 decimals, played ones with ±)."""
    out = [["window", "blind_1", *(c.label for c in BOTH_COLUMNS)]]
    out += [[r.window, r.opponent, *(cell.text() for cell in r.cells)] for r in rows]
    return out


def _markdown(cells: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(row) + " |" for row in cells]
    lines.insert(1, "|" + "---|" * len(cells[0]))
    return lines


def write(rows: Sequence[Row], out: Path, both: Sequence[BothRow] = ()) -> list[Path]:
    """``sensing.csv``, ``sensing.md`` (the tables) and ``sensing.json`` (rows and answers; and
    the both-blind rows, if any)."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "sensing.csv", out / "sensing.md", out / "sensing.json"]
    with written[0].open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["window", "against", *(c.label for c in COLUMNS)])
        for r in rows:
            w.writerow([r.window, r.opponent, *(f"{v:.6f}" for v in r.values)])
    found = answers(rows)
    lines = _markdown(table(rows)) + [""] + _markdown(answer_table(found))
    if both:
        lines += ["", *_markdown(both_table(both))]
    written[1].write_text("\n".join(lines) + "\n")
    data: dict[str, Any] = {"rows": [r.to_dict() for r in rows], "answers": [a.to_dict() for a in found]}
    if both:
        data["both_blind"] = [r.to_dict() for r in both]
    written[2].write_text(json.dumps(data, indent=1) + "\n")
    return written


__all__ = ["BOTH_COLUMNS", "BOTH_OPPONENTS", "COLUMNS", "OPPONENTS", "WINDOWS", "Answer", "BothRow", "Cell", "Column",
           "Row", "answer_table", "answers", "both_blind_cell", "both_table", "run", "run_both_blind", "table", "value",
           "write"]
