"""The fast runner's table seats: a PolicyBot whose information states recur, as tables of its
states (numbered as games meet them) and of each number's move distribution, played a ply of a
whole batch at a time (see :mod:`bots.batch`).

    >>> import bots
    >>> from rbt_arena.rules.game import Game, Seat
    >>> seat = TableSeat.of(bots.load("random"), Seat.BLIND, Game())
    >>> seat.name
    'random'
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from bots.base import Bot, PolicyBot
from bots.play import _bot_fault, _can_interrupt, _fault, call_with_timeout, fast_playable, name_of, timed
from rbt_arena import memo
from rbt_arena.policies import checked_cdf, checked_cdfs
from rbt_arena.rules.batch import Games
from rbt_arena.rules.game import MASK, Game, Seat
from rbt_arena.rules.streams import GAMMA, mix64s, uniform_at

CHUNK = 1 << 14
"""Games per batch: enough that numpy's per-call cost is spread thin, few enough that a batch's
arrays stay in the processor's caches (16,384 was the quickest of 8,192 to 65,536 here)."""


def _kernels() -> Any:
    """The compiled kernels' module, imported when first used (numba's import is 0.4 s)."""
    from rbt_arena.rules import batch_kernels

    return batch_kernels


def _uniforms(keys: np.ndarray, index: np.ndarray, compiled: bool) -> np.ndarray:
    return _kernels().uniforms_at(keys, index) if compiled else uniform_at(keys, index)


class KeyIndex:
    """Rows of ``width`` unsigned 64-bit numbers (masks, state numbers) -> ids, looked up for a
    whole batch at once: a sorted array of the rows' hashes, each hit checked against the row
    itself (so a hash collision is a miss,
    never a wrong id).

        >>> index = KeyIndex(2)
        >>> index.add(np.array([[3, 4], [5, 6]]), np.array([10, 11]))
        >>> index.find(np.array([[5, 6], [4, 3]])).tolist()
        [11, -1]
    """

    def __init__(self, width: int) -> None:
        self.width = width
        self._odd = np.array([(2 * j + 1) * GAMMA & (2**64 - 1) for j in range(width)], dtype=np.uint64)
        self.keys = np.zeros((0, width), dtype=np.uint64)
        self.ids = np.zeros(0, dtype=np.int64)
        self.hashes = np.zeros(0, dtype=np.uint64)  # sorted
        self.order = np.zeros(0, dtype=np.int64)  # row of each sorted hash

    def _hash(self, keys: np.ndarray) -> np.ndarray:
        # The columns times odd constants, summed (wrapping), then mixed once: a collision only
        # costs a miss, since every hit is checked against its row.
        return mix64s(keys.astype(np.uint64) @ self._odd)

    def find(self, keys: np.ndarray) -> np.ndarray:
        """The id of each row of ``keys`` (-1 where it is not in the index)."""
        if not len(self.hashes):
            return np.full(len(keys), -1, dtype=np.int64)
        keys = keys.astype(np.uint64)
        h = self._hash(keys)
        pos = np.minimum(np.searchsorted(self.hashes, h), len(self.hashes) - 1)
        row = self.order[pos]
        hit = (self.hashes[pos] == h) & np.all(self.keys[row] == keys, axis=1)
        return np.where(hit, self.ids[row], -1)

    def add(self, keys: np.ndarray, ids: np.ndarray) -> None:
        """Add rows (not already in the index) with their ids."""
        start = len(self.keys)
        self.keys = np.concatenate([self.keys, keys.astype(np.uint64)])
        self.ids = np.concatenate([self.ids, ids.astype(np.int64)])
        hashes = self._hash(keys)
        sort = np.argsort(hashes, kind="stable")
        at = np.searchsorted(self.hashes, hashes[sort], side="right")  # a merge: O(size), no re-sort
        self.hashes = np.insert(self.hashes, at, hashes[sort])
        self.order = np.insert(self.order, at, start + sort)

    def __len__(self) -> int:
        return len(self.keys)


def unique_rows(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(keys, axis=0, return_inverse=True)`` for rows of integers, by a sort of the
    columns (numpy sorts rows as opaque records, three times slower on the tables' keys).

        >>> new, where = unique_rows(np.array([[2, 1], [1, 5], [2, 1]]))
        >>> new.tolist(), where.tolist()
        ([[1, 5], [2, 1]], [1, 0, 1])
    """
    order = np.lexsort(keys.T[::-1])
    ranked = keys[order]
    first = np.ones(len(keys), dtype=bool)
    first[1:] = np.any(ranked[1:] != ranked[:-1], axis=1)
    where = np.empty(len(keys), dtype=np.int64)
    where[order] = np.cumsum(first) - 1
    return ranked[first], where


class Transitions:
    """A blind seat's information states, numbered as games meet them, and the index of the steps
    between them: ``(state, last move + 1, placement, own marks in it, opponent marks it shows)``
    -> next state. Each table seat has its own, except that bots whose states move alike
    (:meth:`bots.base.PolicyBot.info_dynamics`: ``qmix`` and ``maxbelief`` on one belief tracker)
    share one, so a step one of them has taken costs the other a look-up."""

    def __init__(self) -> None:
        self.states: list[Any] = []
        self.numbers: dict[Any, int] = {}
        self.index = KeyIndex(5)

    def number(self, state: Any) -> int:
        """The number of an information state (a new one if it is new)."""
        number = self.numbers.get(state)
        if number is None:
            number = self.numbers[state] = len(self.states)
            self.states.append(state)
        return number


_SHARED: dict[tuple, Transitions] = memo.table("table seats' shared transitions")


class BatchSeat(Protocol):
    """A seat of the fast runner: a :class:`TableSeat` or a :class:`~bots.drawn_seats.DrawnSeat`.
    :func:`~bots.batch.play_batch` and the vector env drive both through the same two calls."""

    @property
    def name(self) -> str:
        """The bot's name in records."""

    def begin(self, keys: np.ndarray, move_timeout: float | None = None) -> None:
        """A new batch of games, the bot's stream key in each."""

    def moves_in(self, games: Games, part: np.ndarray) -> tuple[np.ndarray, dict[int, str]]:
        """The seat's moves in the games ``part`` (it is to move in each; a blind seat is shown its
        window first): the cells, -1 where the bot failed, and each failure's error by game row."""


class TableSeat:
    """A PolicyBot in one seat as tables: its information states (blind, :class:`Transitions`)
    or boards (sighted) numbered as they are met, and each number's move cdf a row of :attr:`cdfs`."""

    def __init__(self, bot: PolicyBot, seat: Seat, game: Game) -> None:
        self.bot, self.seat, self.game = bot, seat, game
        self.name = name_of(bot)
        self.cells = game.geometry.cells
        # whether the bot gives a ply's new states their cdfs in one call
        self.batches = seat is Seat.BLIND and bot.info_policies([]) is not None
        # Shared with the seats of bots whose states move alike, where a state's cdf is asked apart
        # from its step (batches): else each step's state and cdf are one timed call of its own.
        dynamics = bot.info_dynamics() if self.batches else None
        self.shared = dynamics is not None
        self.transitions = _SHARED.setdefault((dynamics, seat, game), Transitions()) if self.shared else Transitions()
        self._rows: list[list[float] | None] = []  # None: no cdf yet (the start state is never played in)
        self._filled = np.zeros(0, dtype=bool)  # whether each number has its cdf (blind seats)
        self._table = np.zeros((0, self.cells))  # the rows so far (grown, never rebuilt)
        # blind: the transitions' index; sighted: (blind marks, sighted marks) -> row
        self.index = self.transitions.index if seat is Seat.BLIND else KeyIndex(2)
        self.start = -1
        self.batch_policy = bot.batch_policy()  # moves straight from the known board: no tables
        self.steps = bot.batch_info() if seat is Seat.BLIND else None  # a ply's new steps in one call
        self._observations: dict[tuple[int, int, int], tuple] = {}  # (placement, own, shows) -> window
        self.begin(np.zeros(0, dtype=np.uint64))

    # --- the seat's two calls (a drawn seat has them too) --------------------------------------

    def begin(self, keys: np.ndarray, move_timeout: float | None = None) -> None:
        """A new batch of games: the bot's stream key in each, and the clock of its moves; a
        blind seat's information states start."""
        self.keys = np.array(keys, dtype=np.uint64)
        self.info = np.full(len(self.keys), self.start, dtype=np.int64)
        self.last = np.zeros(len(self.keys), dtype=np.int64)  # the last move + 1 (0: none yet)
        self.clock = Clock(self, move_timeout)

    def restart(self, index: np.ndarray, keys: np.ndarray) -> None:
        """New games in the batch's rows ``index``, with these stream keys (a vector env's resets)."""
        self.keys[index], self.info[index], self.last[index] = keys, self.start, 0

    def moves_in(self, games: Games, part: np.ndarray) -> tuple[np.ndarray, dict[int, str]]:
        """The seat's moves in the games ``part`` (see :func:`seat_moves`): the cells, -1 where the
        bot failed, and each failure's error by game row."""
        return seat_moves(self, games, part, self.info, self.last, self.keys, self.clock)

    @staticmethod
    def of(bot: Bot, seat: Seat, game: Game) -> TableSeat | None:
        """The bot's table seat, reset for ``game``; None if it cannot be played on tables."""
        if not fast_playable(bot, game):
            return None
        try:
            bot.reset(seat, _NoRandom(), game)  # type: ignore[arg-type]
            start = bot.info_start()  # type: ignore[attr-defined]
        except Exception:
            return None  # play_game records the forfeit
        seats = bot.__dict__.setdefault("_table_seats", {})
        found = seats.get((seat, game))
        if found is None:
            found = seats[seat, game] = TableSeat(bot, seat, game)  # type: ignore[arg-type]
        found.start = found._number(start, played=False)
        return found

    @property
    def states(self) -> list[Any]:
        """Blind: the information state of each number."""
        return self.transitions.states

    def decisions(self) -> dict[Any, list[float]]:
        """Blind: the cdf of each information state the seat has played in, by state."""
        return {state: row for state, row in zip(self.states, self._rows) if row is not None}

    @property
    def cdfs(self) -> np.ndarray:
        """Row ``i`` is the cdf of information state (or board) number ``i``."""
        self._grow()
        done = len(self._table)
        if done != len(self._rows):
            none = [0.0] * self.cells
            new = np.array([none if r is None else r for r in self._rows[done:]], dtype=np.float64)
            self._table = np.concatenate([self._table, new.reshape(-1, self.cells)])
        return self._table

    def _grow(self) -> None:
        """Rows (empty) for the states that shared transitions numbered since."""
        if self.seat is Seat.BLIND and len(self._rows) < len(self.states):
            more = len(self.states) - len(self._rows)
            self._rows += [None] * more
            self._filled = np.concatenate([self._filled, np.zeros(more, dtype=bool)])

    def _set_row(self, number: int, cdf: list[float]) -> None:
        self._rows[number] = cdf
        self._filled[number] = True
        if number < len(self._table):
            self._table[number] = cdf

    def _number(self, state: Any, played: bool = True) -> int:
        """The number of an information state (with its cdf, if it is ``played`` in)."""
        number = self.transitions.number(state)
        self._grow()
        if played and self._rows[number] is None:
            self._set_row(number, checked_cdf(self.bot.info_policy(state), self.cells, self.name, state))
        return number

    def _blind_step(self, key: list[int], played: bool = True) -> int:
        number, last, p, own, shows = key
        cells = self.game.placements[p]
        obs = (cells, self.game.shown(own, shows, cells))
        return self._number(self.bot.info_next(self.states[number], None if last == 0 else last - 1, obs), played)

    def _next_state(self, key: list[int]) -> int:
        """:meth:`_blind_step` without the cdf: :meth:`_fill_rows` adds those of a ply's new states."""
        return self._blind_step(key, played=False)

    def _steps(self, keys: np.ndarray) -> np.ndarray:
        """The next state of each key (as :meth:`_next_state` gives it) from one call of the bot's
        batch form of ``info_next``; all -1 if that call fails (the keys are then taken one by one,
        where a fault is its game's own)."""
        states, actions, observations = [], [], []
        seen = self._observations
        for number, last, p, own, shows in keys.tolist():
            states.append(self.states[number])
            actions.append(None if last == 0 else last - 1)
            obs = seen.get((p, own, shows))
            if obs is None:
                cells = self.game.placements[p]
                obs = seen[p, own, shows] = (cells, self.game.shown(own, shows, cells))
            observations.append(obs)
        try:
            assert self.steps is not None
            moved = self.steps(states, actions, observations, [None] * len(states))
        except Exception as exc:
            if not _bot_fault(exc):
                raise
            return np.full(len(keys), -1, dtype=np.int64)
        number = self.transitions.number
        return np.array([number(state) for state in moved], dtype=np.int64)

    def _fill_rows(self, numbers: np.ndarray) -> None:
        """The cdfs of the states ``numbers`` that have none yet, from one :meth:`info_policies`
        call: the same floats as :func:`checked_cdf` of each :meth:`info_policy`."""
        self._grow()
        numbers = numbers[~self._filled[numbers]]
        if not len(numbers):
            return
        todo = list(dict.fromkeys(numbers.tolist()))
        states = [self.states[n] for n in todo]
        policies = self.bot.info_policies(states)
        assert policies is not None  # a bot that has a batch form for a game has it for each of its states
        for n, cdf in zip(todo, checked_cdfs(policies, self.cells, self.name, states)):
            self._set_row(n, cdf)

    def _board_row(self, key: list[int]) -> int:
        blind, sighted = key
        board = self.game.shown(blind, sighted, range(self.cells))
        self._rows.append(checked_cdf(self.bot.policy(board), self.cells, self.name, board))
        return len(self._rows) - 1

    def look_up(self, keys: np.ndarray, call: Callable[..., Any], move_timeout: float | None = None
                ) -> tuple[np.ndarray, dict[int, str]]:
        """The number each key leads to (a blind seat's next state, a sighted seat's cdf row),
        calling the bot (through ``call(fn, key)``, the move clock) for keys met the first time;
        and, for rows whose call failed, the error (the bot's fault: its game is forfeited)."""
        found = self.index.find(keys)
        missing = np.flatnonzero(found < 0)
        failed: dict[int, str] = {}
        batched = self.seat is Seat.BLIND and self.batches  # the new states' cdfs in one call, after
        if len(missing):
            new, where = unique_rows(keys[missing])
            step = self._next_state if batched else self._blind_step if self.seat is Seat.BLIND else self._board_row
            numbers = np.full(len(new), -1, dtype=np.int64)
            if batched and self.steps is not None and getattr(call, "seconds", None) is None:
                numbers = self._steps(new)  # untimed: the ply's new steps in one call
            for j, key in enumerate(new.tolist() if numbers.min(initial=0) < 0 else ()):
                try:
                    numbers[j] = call(step, key)
                except BaseException as exc:
                    if not _bot_fault(exc):
                        raise
                    message = _fault(self.seat, exc, move_timeout)
                    failed.update((int(i), message) for i in missing[where == j])
            good = numbers >= 0
            self.index.add(new[good], numbers[good])
            found[missing] = numbers[where]
            if batched and not self.shared:
                self._fill_rows(numbers[good])
        if batched and self.shared:  # steps another seat took may lead to states this one has no cdf for
            self._fill_rows(found[found >= 0])
        return found, failed

    def draw(self, rows: np.ndarray, u: np.ndarray, compiled: bool = False) -> np.ndarray:
        """The cell each uniform ``u`` picks from cdf row ``rows`` (:func:`bots.base.draw`)."""
        return draw_rows(self.cdfs, rows, u, compiled)


def draw_rows(table: np.ndarray, rows: np.ndarray, u: np.ndarray, compiled: bool = False) -> np.ndarray:
    """The cell each uniform ``u[i]`` picks from row ``rows[i]`` of the cdf ``table``
    (:func:`bots.base.draw`), by the compiled kernel or by numpy."""
    if compiled:
        return _kernels().draw(table, rows, u)
    cdf = table[rows]
    cells = np.count_nonzero(cdf <= (u * cdf[:, -1])[:, None], axis=1)
    return np.minimum(cells, table.shape[1] - 1)


class _NoRandom:
    """Given to bots played on tables in place of a generator: the runner draws their moves, so
    information-state functions that draw would silently change the game."""

    def __getattr__(self, name: str) -> Any:
        raise RuntimeError("a PolicyBot's info_next/info_policy/policy must not use self.rng: "
                           "the runner draws its moves from their distributions")


class Clock:
    """The move clock of a table seat: its bot's calls, timed as :func:`bots.play_game` times a move."""

    def __init__(self, seat: TableSeat, move_timeout: float | None) -> None:
        self.seconds = move_timeout if timed(seat.bot) else None
        self.move_timeout = move_timeout
        self.interrupt = self.seconds is not None and _can_interrupt()

    def __call__(self, fn: Callable[..., Any], key: Any) -> Any:
        return call_with_timeout(fn, self.seconds, self.interrupt, key)


def seat_moves(seat: TableSeat, games: Games, part: np.ndarray, info: np.ndarray, last: np.ndarray,
               keys: np.ndarray, clock: Clock) -> tuple[np.ndarray, dict[int, str]]:
    """The moves of ``seat`` in the games ``part`` (all with it to move; a blind seat is shown its
    window first) drawn with its stream keys ``keys`` (one per game of ``games``): the cells
    (-1 where the bot failed) and each failure's error, by game row. A blind seat's information
    state numbers ``info`` and last moves + 1 ``last`` (arrays over ``games``) move on."""
    blind = seat.seat is Seat.BLIND
    if blind:
        games.sense(part)
    # The bot's t-th move takes word t of its stream: its moves so far.
    made = games.turns[part] - 1 if blind else games.plies[part] - games.turns[part]
    u = _uniforms(keys[part], made, games.compiled)
    if seat.batch_policy is not None:
        own, known = (games.blind[part], games.seen[part]) if blind else (games.sighted[part], games.blind[part])
        table, rows = seat.batch_policy(own, known)
        return draw_rows(table, rows, u, games.compiled), {}
    if blind:
        p = games.placement[part]
        lookup = np.stack([info[part].astype(MASK), last[part].astype(MASK), p.astype(MASK),
                           games.blind[part] & games.masks[p], games.visible[part]], 1)
    else:
        lookup = np.stack([games.blind[part], games.sighted[part]], 1)
    rows, failed = seat.look_up(lookup, clock, clock.move_timeout)
    cells = np.full(len(part), -1, dtype=np.int64)
    good = rows >= 0
    cells[good] = seat.draw(rows[good], u[good], games.compiled)
    if blind:
        info[part[good]], last[part[good]] = rows[good], cells[good] + 1
    return cells, {int(part[i]): message for i, message in failed.items()}


__all__ = ["CHUNK", "BatchSeat", "Clock", "KeyIndex", "TableSeat", "Transitions", "draw_rows", "seat_moves",
           "unique_rows"]
