"""A recorded game fed to a bot, ply by ply: where would it now play otherwise (``rbt playback``)?

At each of its seat's turns the bot is asked for a move with exactly the observation it had and
the draws the recorded bot had; then the recorded move is played, whatever it answered.
"""

from __future__ import annotations

from dataclasses import dataclass

from bots.base import Bot
from rbt_arena.envs.aec import raw_env
from rbt_arena.rules.game import Seat
from rbt_arena.rules.streams import Rng, bot_key
from tournaments.storage.history import GameHistory, ReplayError


@dataclass(frozen=True)
class Difference:
    """A ply where a bot now plays otherwise than the recorded game."""

    ply: int
    recorded: int
    now: int | None
    error: str | None = None

    def __str__(self) -> str:
        now = f"raises {self.error}" if self.error else f"plays {self.now}"
        return f"ply {self.ply}: recorded {self.recorded}, now {now}"


def playback(history: GameHistory, bot: Bot, seat: Seat) -> list[Difference]:
    """Feed the recorded game to ``bot`` in ``seat``: at each of its turns it is asked for a move
    with exactly the observation it would have had, and the recorded move is played whatever it
    answers. It draws the numbers the recorded bot drew (the stream of the recorded spec and seat,
    or the store's paired one), so a new version of a bot is compared under the same luck."""
    game = history.game
    env = raw_env.for_game(game)
    env.reset(seed=history.seed)
    recorded = history.blind if seat is Seat.BLIND else history.sighted
    bot.reset(seat, Rng(bot_key(history.seed, seat.value, history.streams or recorded)), game)
    out = []
    for n, move in enumerate(history.moves):
        shown = [list(w) for w in env.game_state.windows]
        if shown != history.windows[: len(shown)]:
            raise ReplayError(f"the recorded game does not replay from its seed: window {len(shown)} was "
                              f"{history.windows[len(shown) - 1]} in the record, {shown[-1]} now")
        if Seat.parse(env.agent_selection) is seat:
            obs, info = env.observe(seat.agent), dict(env.infos[seat.agent])
            try:
                now = bot.act(obs, info)
            except Exception as exc:  # a changed bot that now fails is a difference, not a crash
                out.append(Difference(n + 1, move, None, f"{type(exc).__name__}: {exc}"))
            else:
                if now != move:
                    out.append(Difference(n + 1, move, now))
        env.step(move)
    return out


__all__ = ["Difference", "playback"]
