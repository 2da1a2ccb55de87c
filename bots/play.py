"""Play one game between two bots and return its record — the runner behind ``rbt match``,
tournaments and Monte Carlo experiments.

    >>> import bots
    >>> rec = play_game(bots.load("qmix"), bots.load("random"), GameInfo(), seed=1)
    >>> rec.reason in ("win", "draw", "illegal")
    True

It drives :class:`rbt_arena.raw_env` directly (no wrapper stack) with the same seeding as
``rbt_arena.env()``: the record is identical to a game played through the wrapped env.

:func:`play_games` is the fast runner: a batch of seeds, the same records as ``play_game``.
"""

from __future__ import annotations

import gc
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from bots.base import Bot, GameInfo, PolicyBot, cdf_of, draw
from bots.streams import MAX_SEED, draws
from rbt_arena.env import BLIND, SIGHTED, check_action, raw_env
from rbt_arena.rules import board_to_text, mask_of, placements, play


@dataclass
class GameRecord:
    """Everything needed to score and replay a game. ``winner`` is a seat name or None."""

    blind: str
    sighted: str
    seed: int
    moves: list[int] = field(default_factory=list)
    windows: list[list[int]] = field(default_factory=list)
    reason: str = ""
    winner: str | None = None
    error: str | None = None
    duration: float = 0.0

    @property
    def blind_return(self) -> int:
        return {None: 0, "blind": 1, "sighted": -1}[self.winner]

    def to_dict(self) -> dict[str, Any]:
        return {"blind": self.blind, "sighted": self.sighted, "seed": self.seed, "moves": list(self.moves),
                "windows": [list(w) for w in self.windows], "reason": self.reason, "winner": self.winner,
                "error": self.error, "duration": self.duration, "blind_return": self.blind_return}


class MoveTimeout(Exception):
    pass


def seeds(seed: int) -> tuple[int, np.random.Generator, np.random.Generator]:
    """The env seed and the two bots' generators of game seed ``seed``."""
    env_ss, blind_ss, sighted_ss = np.random.SeedSequence(seed).spawn(3)
    return (
        int(env_ss.generate_state(1, np.uint64)[0] >> np.uint64(1)),
        np.random.default_rng(blind_ss),
        np.random.default_rng(sighted_ss),
    )


def _on_alarm(signum, frame):
    raise MoveTimeout


def _can_interrupt() -> bool:
    """Whether moves can be interrupted by SIGALRM here; installs the handler if so."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        return False
    if signal.getsignal(signal.SIGALRM) is not _on_alarm:
        signal.signal(signal.SIGALRM, _on_alarm)  # harmless while no timer is armed
    return True


def call_with_timeout(fn: Callable[[], Any], timeout: float | None, interrupt: bool | None = None) -> Any:
    """Run ``fn()``; raise :class:`MoveTimeout` once it has run ``timeout`` seconds.

    In the main thread it is interrupted by SIGALRM; elsewhere it is timed and judged after.
    """
    if not timeout:
        return fn()
    if interrupt is None:
        interrupt = _can_interrupt()
    if interrupt:
        signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            return fn()
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    start = time.perf_counter()
    result = fn()
    if time.perf_counter() - start > timeout:
        raise MoveTimeout
    return result


_ENVS: dict[GameInfo, raw_env] = {}


def _env(game: GameInfo) -> raw_env:
    if game not in _ENVS:
        _ENVS[game] = raw_env(window=game.window, rotate=game.rotate, blind_first=game.blind_first)
    return _ENVS[game]


def play_game(
    blind: Bot, sighted: Bot, game: GameInfo, seed: int, move_timeout: float | None = None
) -> GameRecord:
    """Play one game; a bot that raises, returns a non-cell or runs out of time forfeits."""
    start = time.perf_counter()
    env_seed, blind_rng, sighted_rng = seeds(seed)
    record = GameRecord(blind.spec or type(blind).__name__, sighted.spec or type(sighted).__name__, seed)
    env = _env(game)
    env.reset(seed=env_seed)
    players = {BLIND: blind, SIGHTED: sighted}
    interrupt = bool(move_timeout) and _can_interrupt()
    seat_of = {BLIND: "blind", SIGHTED: "sighted"}
    try:
        for agent, rng in ((BLIND, blind_rng), (SIGHTED, sighted_rng)):
            current = agent
            players[agent].reset(seat_of[agent], rng, game)
        while env.reason is None:
            current = env.agent_selection
            bot = players[current]
            obs, info = env.observe(current), dict(env.infos[current])
            move = call_with_timeout(lambda: bot.act(obs, info), move_timeout, interrupt)
            env.step(check_action(f"{seat_of[current]} bot {record.blind if current == BLIND else record.sighted}", move))
    except (Exception, SystemExit) as exc:  # any bot fault ends only this game
        _forfeit(record, seat_of[current], exc, move_timeout)
    else:
        record.reason = env.reason
        record.winner = None if env.winner is None else seat_of[env.winner]
    record.moves = list(env.moves)
    record.windows = [list(w) for w in env.windows]
    record.duration = time.perf_counter() - start
    return record


def _forfeit(record: GameRecord, seat: str, exc: BaseException, move_timeout: float | None) -> None:
    """``seat`` loses the game by a fault: ``exc`` raised while it was to move."""
    record.reason = "forfeit"
    record.winner = "sighted" if seat == "blind" else "blind"
    if isinstance(exc, MoveTimeout):
        record.error = f"{seat} bot exceeded the move time limit of {move_timeout} s"
    else:
        record.error = f"{seat} bot failed: {type(exc).__name__}: {exc}"


# --- the fast runner ----------------------------------------------------------------------


def play_games(
    blind: Bot, sighted: Bot, game: GameInfo, seeds: Sequence[int], move_timeout: float | None = None
) -> list[GameRecord]:
    """Play one game per seed: the same records as ``[play_game(blind, sighted, game, s,
    move_timeout) for s in seeds]`` (durations aside), many times faster when both bots are
    :class:`~bots.base.PolicyBot`\\ s that keep its ``act``.

        >>> import bots
        >>> recs = play_games(bots.load("random"), bots.load("random"), GameInfo(), range(100))
        >>> recs[7].moves == play_game(bots.load("random"), bots.load("random"), GameInfo(), 7).moves
        True

    Such games are played on the rules directly: the bots' information states and move
    distributions are memoized per bot (``info_next``, ``info_policy`` and ``policy`` must be
    pure functions, as exact evaluation already assumes) and the moves drawn from the seeded
    generators that ``play_game`` would give them (:mod:`bots.streams`). Any other bot, or a seed
    outside ``[0, 2**128)``, is played by :func:`play_game`.
    """
    seeds = list(seeds)
    seats = _Seat.of(blind, "blind", game), _Seat.of(sighted, "sighted", game)
    if None in seats or blind is sighted or not all(type(s) is int and 0 <= s < MAX_SEED for s in seeds):
        return [play_game(blind, sighted, game, s, move_timeout) for s in seeds]
    table = _Table(*seats, game, move_timeout)
    with collector_paused():
        return [table.play(seed, *rows) for seed, *rows in zip(seeds, *draws(seeds, len(table.spots)))]


@contextmanager
def collector_paused() -> Iterator[None]:
    """No cyclic garbage collection inside: batches of games make many small acyclic objects,
    and collector passes over the growing memos cost ~20 % of the time."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


def fast_playable(bot: Bot) -> bool:
    """Whether :func:`play_games` plays ``bot`` on the rules: a PolicyBot that keeps its ``act``."""
    return isinstance(bot, PolicyBot) and type(bot).act is PolicyBot.act


class _NoRandom:
    """Given to bots played by the fast runner in place of a generator: the runner draws their
    moves, so information-state functions that draw would silently change the game."""

    def __getattr__(self, name: str) -> Any:
        raise RuntimeError("a PolicyBot's info_next/info_policy/policy must not use self.rng: "
                           "the runner draws its moves from their distributions")


class _Seat:
    """A PolicyBot in one seat, with its memoized transitions and move distributions."""

    def __init__(self, bot: PolicyBot) -> None:
        self.bot = bot
        # blind: (state, own last move, placement, own and opponent marks in it) -> (state, cdf)
        self.steps: dict[tuple, tuple[Any, list[float]]] = {}
        self.cdfs: dict[Any, list[float]] = {}  # blind: per information state; sighted: per
        # (blind seat's marks, sighted seat's marks)

    @staticmethod
    def of(bot: Bot, seat: str, game: GameInfo) -> _Seat | None:
        """The bot's seat, reset for ``game``; None if the fast runner cannot play it."""
        if not fast_playable(bot):
            return None
        try:
            bot.reset(seat, _NoRandom(), game)
            start = bot.info_start()
        except Exception:
            return None  # play_game records the forfeit
        found = bot.__dict__.setdefault("_fast_seats", {}).setdefault((seat, game), _Seat(bot))
        found.start = start  # the information state before the first window
        return found

    def blind_step(self, key: tuple, obs: tuple) -> tuple[Any, list[float]]:
        """The information state after transition ``key`` (``obs`` its window) and its cdf."""
        state = self.bot.info_next(key[0], key[1], obs)
        cdf = self.cdfs.get(state)
        if cdf is None:
            cdf = self.cdfs[state] = cdf_of(self.bot.info_policy(state))
        found = self.steps[key] = (state, cdf)
        return found

    def sighted_cdf(self, blind: int, sighted: int, game: GameInfo) -> list[float]:
        """The cdf on the board where the seats have these marks."""
        x, o = (blind, sighted) if game.blind_first else (sighted, blind)
        cdf = self.cdfs[blind, sighted] = cdf_of(self.bot.policy(board_to_text(x, o)))
        return cdf


class _Table:
    """Two seats and a game: plays seeded games on the rules (see :func:`play_games`)."""

    def __init__(self, blind: _Seat, sighted: _Seat, game: GameInfo, move_timeout: float | None) -> None:
        self.blind, self.sighted, self.game, self.move_timeout = blind, sighted, game, move_timeout
        self.names = tuple(s.bot.spec or type(s.bot).__name__ for s in (blind, sighted))
        self.spots = [(cells, mask_of(cells)) for cells in placements(game.window, game.rotate)]
        self.interrupt = bool(move_timeout) and _can_interrupt()

    def _timed(self, fn: Callable[[], Any]) -> Any:
        return call_with_timeout(fn, self.move_timeout, self.interrupt)

    def play(self, seed: int, spot_draws: list[int], blind_draws: list[float], sighted_draws: list[float]) -> GameRecord:
        """One game, given the draws of its three generators (see :func:`bots.streams.draws`)."""
        start = time.perf_counter()
        spot_draws, blind_draws, sighted_draws = iter(spot_draws), iter(blind_draws), iter(sighted_draws)
        blind, sighted, spots = self.blind, self.sighted, self.spots
        record = GameRecord(*self.names, seed)
        moves, windows = record.moves, record.windows
        mine = theirs = 0  # the blind seat's marks and the sighted seat's
        blind_turn = self.game.blind_first
        state, last = blind.start, None
        try:
            while True:
                if blind_turn:
                    p = next(spot_draws)
                    cells, wmask = spots[p]
                    windows.append(list(cells))
                    key = (state, last, p, mine & wmask, theirs & wmask)
                    found = blind.steps.get(key)
                    if found is None:
                        obs = (cells, _window_contents(cells, mine, theirs, self.game))
                        found = self._timed(lambda: blind.blind_step(key, obs))
                    state, cdf = found
                    last = cell = draw(cdf, next(blind_draws))
                    moves.append(cell)
                    mine, reason = play(mine, theirs, cell)
                else:
                    cdf = sighted.cdfs.get((mine, theirs))
                    if cdf is None:
                        cdf = self._timed(lambda: sighted.sighted_cdf(mine, theirs, self.game))
                    cell = draw(cdf, next(sighted_draws))
                    moves.append(cell)
                    theirs, reason = play(theirs, mine, cell)
                if reason is not None:
                    break
                blind_turn = not blind_turn
        except (Exception, SystemExit) as exc:
            _forfeit(record, "blind" if blind_turn else "sighted", exc, self.move_timeout)
        else:
            seat, other = ("blind", "sighted") if blind_turn else ("sighted", "blind")
            record.reason, record.winner = reason, {"win": seat, "illegal": other, "draw": None}[reason]
        record.duration = time.perf_counter() - start
        return record


def _window_contents(cells: tuple[int, ...], own: int, other: int, game: GameInfo) -> str:
    """What the blind seat sees in a window, over ``.XO`` (as :func:`bots.base.window_of` reads it)."""
    mine, theirs = game.mark("blind"), game.mark("sighted")
    return "".join(mine if own >> c & 1 else theirs if other >> c & 1 else "." for c in cells)
