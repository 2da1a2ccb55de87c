"""A recorded game fed to a bot, ply by ply: where would it now play otherwise (``rbt playback``)?

At each of its seat's turns the bot is asked for a move with exactly the observation it had and
the draws the recorded bot had; then the recorded move is played, whatever it answered (a
:class:`bots.PolicyBot` is told so: its history holds the recorded move, so that its belief
follows the game; another bot that remembers its own answers may be confused from its first
difference on).
"""

from __future__ import annotations

from dataclasses import dataclass

from bots.base import Bot, PolicyBot
from rbt_arena.envs.aec import raw_env
from rbt_arena.rules.game import Seat
from rbt_arena.rules.streams import Rng, bot_key
from tournaments.storage.history import GameHistory, ReplayError


@dataclass(frozen=True)
class Difference:
    """A ply where a bot now plays otherwise than the recorded game (under chosen sensing, or
    looks elsewhere: ``window``, the placement numbers)."""

    ply: int
    recorded: int
    now: int | None
    error: str | None = None
    window: bool = False

    def __str__(self) -> str:
        if self.window:
            now = f"raises {self.error}" if self.error else f"looks through placement {self.now}"
            return f"ply {self.ply}: recorded window placement {self.recorded}, now {now}"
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
    out: list[Difference] = []
    agent = game.agent(seat)
    for n, move in enumerate(history.moves):
        if env.game_state.to_sense is not None:  # chosen sensing: the recorded window, then the move
            out += _sense(env, history, bot, seat, n)
        shown = [list(w) for w in env.game_state.windows]
        if shown != history.windows[: len(shown)]:
            raise ReplayError(f"the recorded game does not replay from its seed: window {len(shown)} was "
                              f"{history.windows[len(shown) - 1]} in the record, {shown[-1]} now")
        if game.seat_of(env.agent_selection) is seat:
            obs, info = env.observe(agent), dict(env.infos[agent])
            try:
                now = bot.act(obs, info)
            except Exception as exc:  # a changed bot that now fails is a difference, not a crash
                out.append(Difference(n + 1, move, None, f"{type(exc).__name__}: {exc}"))
            else:
                if now != move:
                    out.append(Difference(n + 1, move, now))
            if isinstance(bot, PolicyBot) and bot.history and game.is_blind(seat):
                bot.history = (*bot.history[:-1], move)  # it remembers the move played, not its answer
        env.step(move)
    return out


def _sense(env: raw_env, history: GameHistory, bot: Bot, seat: Seat, n: int) -> list[Difference]:
    """Play the recorded window of the turn of ply ``n + 1`` (asking ``bot`` where it would look,
    if it is its turn); the difference, if it looks elsewhere."""
    game, state = history.game, env.game_state
    turn = len(state.windows)
    if turn >= len(history.windows):
        raise ReplayError(f"the recorded game has no window for ply {n + 1}")
    placement = game.placement_numbers.get(tuple(history.windows[turn]))
    if placement is None:
        raise ReplayError(f"the recorded window {history.windows[turn]} is not a placement of {game.describe()}")
    found: list[Difference] = []
    if state.to_sense is seat:
        agent = game.agent(seat)
        try:
            now = bot.sense(env.observe(agent), dict(env.infos[agent]))
        except Exception as exc:
            found.append(Difference(n + 1, placement, None, f"{type(exc).__name__}: {exc}", window=True))
        else:
            valid = type(now) is int and 0 <= now < len(game.placements)
            if not valid:
                found.append(Difference(n + 1, placement, None, f"not a window placement: {now!r}", window=True))
            elif game.placements[now] != game.placements[placement]:  # placements showing the same cells are one
                found.append(Difference(n + 1, placement, now, window=True))
    env.step(game.geometry.cells + placement)
    return found


__all__ = ["Difference", "playback"]
