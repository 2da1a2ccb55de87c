"""Play games between two bots and return their records: the runner behind ``rbt match``,
tournaments and Monte Carlo experiments.

    >>> import bots
    >>> rec = play_game(bots.load("qmix"), bots.load("random"), Game(), seed=1)
    >>> rec.outcome.reason in (Reason.WIN, Reason.DRAW, Reason.ILLEGAL)
    True

:func:`play_game` drives :class:`rbt_arena.raw_env` with game seed ``seed``: the same windows as
``env.reset(seed=seed)``, and each bot reset with its own stream of that seed
(:mod:`rbt_arena.rules.streams`). :func:`bots.batch.play_games` is the fast runner: a batch of
seeds, the same records as ``play_game``.
"""

from __future__ import annotations

import gc
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from bots.base import Bot, PolicyBot
from bots.isolation.faults import BotCrashed, BotFailed, MoveTimeout
from rbt_arena import memo
from rbt_arena.rules.game import BLIND, SIGHTED, Game, Outcome, Reason, Seat
from rbt_arena.rules.streams import Rng, bot_key

__all__ = ["GameRecord", "Reason", "fast_playable", "name_of", "play_game"]


@dataclass(slots=True)
class GameRecord:
    """Everything needed to score and replay a game."""

    blind: str
    sighted: str
    seed: int
    moves: list[int] = field(default_factory=list)
    windows: list[list[int]] = field(default_factory=list)
    outcome: Outcome | None = None
    error: str | None = None
    duration: float = 0.0
    move_times: list[float] | None = None
    """Seconds each move took, in order, for games played move by move (None: the fast runner)."""

    @property
    def reason(self) -> str:
        return "" if self.outcome is None else self.outcome.reason.value

    @property
    def winner(self) -> str | None:
        return None if self.outcome is None or self.outcome.winner is None else self.outcome.winner.value

    @property
    def blind_return(self) -> int:
        return 0 if self.outcome is None else self.outcome.blind_return

    def to_dict(self) -> dict[str, Any]:
        """The record as a store row (reason and winner as the seats' and reasons' names)."""
        outcome = self.outcome
        reason, winner = ("", None) if outcome is None else STORED[outcome]
        return {"blind": self.blind, "sighted": self.sighted, "seed": self.seed, "moves": self.moves,
                "windows": self.windows, "reason": reason, "winner": winner, "error": self.error,
                "duration": self.duration, "blind_return": 0 if outcome is None else outcome.blind_return,
                "move_times": self.move_times}


STORED = {o: (o.reason.value, None if o.winner is None else o.winner.value) for o in Outcome}
"""Each outcome as it is stored: its reason and its winner's name (plain strings)."""


def name_of(bot: Bot) -> str:
    """A bot's name in records and in the key of its stream: its spec, else its class name."""
    return bot.spec or type(bot).__name__


def _on_alarm(signum: int, frame: Any) -> None:
    raise MoveTimeout


def _can_interrupt() -> bool:
    """Whether moves can be interrupted by SIGALRM here; installs the handler if so."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        return False
    if signal.getsignal(signal.SIGALRM) is not _on_alarm:
        signal.signal(signal.SIGALRM, _on_alarm)  # harmless while no timer is armed
    return True


def call_with_timeout(fn: Callable[..., Any], timeout: float | None, interrupt: bool | None = None,
                      *args: Any) -> Any:
    """Run ``fn(*args)``; raise :class:`MoveTimeout` once it has run ``timeout`` seconds.

    In the main thread it is interrupted by SIGALRM; elsewhere it is timed and judged after.
    """
    if not timeout:
        return fn(*args)
    if interrupt is None:
        interrupt = _can_interrupt()
    if interrupt:
        signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            return fn(*args)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    start = time.perf_counter()
    result = fn(*args)
    if time.perf_counter() - start > timeout:
        raise MoveTimeout
    return result


_ENVS: dict[Game, Any] = memo.table("runner envs")


def _env(game: Game) -> Any:
    """This process's raw env of ``game`` (PettingZoo loads on first use: the fast runner needs none)."""
    if game not in _ENVS:
        from rbt_arena.envs.aec import raw_env

        _ENVS[game] = raw_env.for_game(game)
    return _ENVS[game]


def play_game(blind: Bot, sighted: Bot, game: Game, seed: int, move_timeout: float | None = None,
              streams: str | None = None) -> GameRecord:
    """Play one game. A bot that raises (anything: ``KeyboardInterrupt`` and ``SystemExit`` too,
    but for a real Ctrl-C, see :func:`note_ctrl_c`), returns a non-cell or runs out of time
    forfeits. ``move_timeout`` limits each ``reset`` and move of the bots that :func:`timed`
    names; an :class:`~bots.isolation.isolated.IsolatedBot` keeps its own clock. Each move's time is kept
    in the record. Each bot draws from the stream of its spec and seat, or, with ``streams``, of
    that name and its seat (so that two bots in one seat draw the same numbers: paired games)."""
    start = time.perf_counter()
    env = _env(game)
    env.reset(seed=seed)
    players = {BLIND: blind, SIGHTED: sighted}
    clocks = {seat: move_timeout if timed(bot) else None for seat, bot in players.items()}
    interrupt = any(clocks.values()) and _can_interrupt()
    times: list[float] = []
    current, error = BLIND, None
    try:
        for current, bot in players.items():
            call_with_timeout(bot.reset, clocks[current], interrupt, current,
                              Rng(bot_key(seed, current.value, streams or name_of(bot))), game)
        cells, sensed = game.geometry.cells, 0.0
        while env.game_state.outcome is None:
            agent = env.agent_selection
            current = game.seat_of(agent)
            bot = players[current]
            obs, info = env.observe(agent), dict(env.infos[agent])
            asked = time.perf_counter()
            if env.game_state.to_sense is current:  # chosen sensing: the bot's window first
                placement = call_with_timeout(bot.sense, clocks[current], interrupt, obs, info)
                sensed = time.perf_counter() - asked  # a turn's time is its sense and its move
                env.step(cells + _checked(f"{current.value} bot {name_of(bot)}", placement, len(game.placements),
                                          "window placement"))
                continue
            move = call_with_timeout(bot.act, clocks[current], interrupt, obs, info)
            times.append(time.perf_counter() - asked + sensed)
            sensed = 0.0
            env.step(_checked(f"{current.value} bot {name_of(bot)}", move, cells))
    except BaseException as exc:  # any bot fault ends only this game
        if not _bot_fault(exc):
            raise
        env.game_state.forfeit(current)
        error = _fault(current, exc, move_timeout)
    state = env.game_state
    record = GameRecord(name_of(blind), name_of(sighted), seed, list(state.moves), [list(w) for w in state.windows],
                        state.outcome, error, time.perf_counter() - start, times)
    for bot in players.values():
        _tell(bot, record)
    return record


def _tell(bot: Bot, record: GameRecord) -> None:
    """The bot's ``game_over`` hook; what it raises changes nothing."""
    try:
        bot.game_over(record.outcome, record)
    except BaseException as exc:
        if not _bot_fault(exc):
            raise


def timed(bot: Bot) -> bool:
    """Whether the runners time a bot's calls with an alarm: every bot in this process but the
    built-in ones (trusted and exact: they give the same results on any machine). An isolated bot
    keeps its own clock."""
    from bots.isolation.isolated import IsolatedBot
    from bots.loading import is_builtin_bot

    return not isinstance(bot, IsolatedBot) and not is_builtin_bot(bot)


_CTRL_C = threading.Event()
_NOTING = threading.Event()


def note_ctrl_c() -> None:
    """Let a real Ctrl-C be told from a bot's own ``KeyboardInterrupt``: from now on SIGINT sets a
    flag before it raises, and a ``KeyboardInterrupt`` that a bot raises without it is that bot's
    fault (a forfeit). Without this, a ``KeyboardInterrupt`` always stops the run. Call it in the
    main thread (the command line and tournament workers do)."""
    def on_sigint(signum: int, frame: Any) -> None:
        _CTRL_C.set()
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, on_sigint)
    _NOTING.set()


def ctrl_c_pressed() -> bool:
    """Whether a real Ctrl-C has come since :func:`note_ctrl_c` (its ``KeyboardInterrupt`` can be
    lost: raised inside a finalizer that a garbage collection runs, Python only prints it)."""
    return _CTRL_C.is_set()


def _bot_fault(exc: BaseException) -> bool:
    """Whether ``exc``, raised while a bot was called, is the bot's fault (else: stop)."""
    if isinstance(exc, KeyboardInterrupt):
        return _NOTING.is_set() and not _CTRL_C.is_set()
    return True


def _checked(who: str, move: Any, cells: int, what: str = "cell") -> int:
    from rbt_arena.envs.aec import check_action

    return check_action(who, move, cells, 0, what)


def _fault(seat: Seat, exc: BaseException, move_timeout: float | None) -> str:
    """The stored error of a forfeit by ``seat``: ``exc`` was raised while it was to move."""
    if isinstance(exc, MoveTimeout):
        detail = f" ({exc})" if str(exc) else ""
        return f"{seat.value} bot exceeded the move time limit of {move_timeout} s{detail}"
    if isinstance(exc, (BotFailed, BotCrashed)):
        return f"{seat.value} bot failed: {exc}"
    return f"{seat.value} bot failed: {type(exc).__name__}: {exc}"


# --- what the fast runner (bots.batch) needs ---------------------------------------------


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


def fast_playable(bot: Bot, game: Game) -> bool:
    """Whether :func:`bots.batch.play_games` plays ``bot`` on tables in ``game``: a deterministic
    PolicyBot that keeps its ``act``, has no ``game_over`` hook and whose information states recur
    there (:meth:`bots.base.PolicyBot.states_recur`: the runner memoises them), in a game of random
    windows and one blind seat (the others are played game by game)."""
    return (isinstance(bot, PolicyBot) and type(bot).act is PolicyBot.act and type(bot).game_over is Bot.game_over
            and bot.deterministic and bot.states_recur(game) and game.paper_model)
