"""Play one game between two bots and return its record — the runner behind ``rbt match``,
tournaments and Monte Carlo experiments.

    >>> rec = play_game(bots.load("qmix"), bots.load("random"), GameInfo(), seed=1)
    >>> rec.reason in ("win", "draw", "illegal")
    True

It drives :class:`rbt_arena.raw_env` directly (no wrapper stack) with the same seeding as
``rbt_arena.env()``: the record is identical to a game played through the wrapped env.
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from bots.base import Bot, GameInfo
from rbt_arena.env import BLIND, SIGHTED, check_action, raw_env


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
    except MoveTimeout:
        _forfeit(record, seat_of[current], f"{seat_of[current]} bot exceeded the move time limit of {move_timeout} s")
    except (Exception, SystemExit) as exc:  # any bot fault ends only this game
        _forfeit(record, seat_of[current], f"{seat_of[current]} bot failed: {type(exc).__name__}: {exc}")
    else:
        record.reason = env.reason
        record.winner = None if env.winner is None else seat_of[env.winner]
    record.moves = list(env.moves)
    record.windows = [list(w) for w in env.windows]
    record.duration = time.perf_counter() - start
    return record


def _forfeit(record: GameRecord, seat: str, error: str) -> None:
    record.reason = "forfeit"
    record.winner = "sighted" if seat == "blind" else "blind"
    record.error = error
