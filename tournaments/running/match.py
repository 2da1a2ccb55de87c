"""One pairing played in this process (bots given by file, module or entry point isolated in
their own): ``rbt match BLIND SIGHTED``.

    >>> result = match("qmix", "random", Game(), games=200)
    >>> result.games == result.win + result.draw + result.loss + result.illegal + result.forfeit
    True
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

import bots
from bots.batch import play_games, play_tables, table_seats
from bots.loading import check_spec
from rbt_arena.errors import RBTError
from rbt_arena.rules.batch import OUTCOMES, RETURNS
from rbt_arena.rules.game import Game, Outcome, Seat
from rbt_arena.rules.streams import game_seeds
from tournaments.running.players import Players, Referee
from tournaments.running.schedule import game_seed
from tournaments.statistics.stats import mean_ci


def _role(seat: str, game: Game | None) -> tuple[str, str]:
    """The role ``seat`` plays in ``game`` and how a refusal names it."""
    if game is not None and seat == "sighted" and game.both_blind:
        return "blind", "blind (the second seat of a both-blind game)"
    return seat, seat


def load_for_seat(spec: str, seat: str, game: Game | None = None) -> bots.Bot:
    """Load ``spec`` in this process, check it can sit ``seat`` (and play ``game``), or raise a
    clear error."""
    bot = bots.load(spec)
    role, named = _role(seat, game)
    if role not in bot.seats:
        raise bots.BotLoadError(f"bot {spec!r} cannot sit {named}; it plays {', '.join(bot.seats) or 'no seat'}")
    if game is not None:
        bot.check(game)
    return bot


def _seated(players: Players, spec: str, seat: str, game: Game) -> bots.Bot:
    check_spec(spec)
    try:
        bot = players.prepared(spec, seat, game)
    except RBTError:
        raise
    except Exception as exc:  # a bot process that died or hung while loading, say
        raise bots.BotLoadError(f"bot {spec!r} failed to load: {exc}") from None
    role, named = _role(seat, game)
    if role not in bot.seats:
        raise bots.BotLoadError(f"bot {spec!r} cannot sit {named}; it plays {', '.join(bot.seats) or 'no seat'}")
    return bot


@dataclass(frozen=True)
class MatchResult:
    """The blind seat's results over the games of a match, counted as ``rbt evaluate`` counts
    probabilities: ``win`` (any blind win, a sighted illegal move or forfeit included),
    ``draw``, ``loss`` (the sighted seat's k in a row), ``illegal`` and ``forfeit`` (the blind
    seat's own). ``expected_return`` is the mean blind return, ``ci95`` its 95 % half-width."""

    blind: str
    sighted: str
    games: int
    win: int
    draw: int
    loss: int
    illegal: int
    forfeit: int
    expected_return: float
    ci95: float
    errors: tuple[tuple[str, int], ...] = ()
    """Why games were forfeited: each distinct error and how many games it ended, most first."""

    def to_dict(self) -> dict[str, Any]:
        """The documented JSON form (``rbt match --json``)."""
        return {"expected_return": self.expected_return, "ci95": self.ci95, "win": self.win, "draw": self.draw,
                "loss": self.loss, "illegal": self.illegal, "forfeit": self.forfeit, "games": self.games}


def match(blind_spec: str, sighted_spec: str, game: Game, games: int = 100, seed: int = 0,
          referee: Referee | None = None) -> MatchResult:
    """Play ``games`` games of one pairing (game ``i`` has the seed ``game_seed(seed, i)``)."""
    players = Players(referee or Referee())
    errors: tuple[tuple[str, int], ...] = ()  # the fast runner's table bots keep no records
    try:
        blind = _seated(players, blind_spec, "blind", game)
        sighted = _seated(players, sighted_spec, "sighted", game)
        seats = table_seats(blind, sighted, game)
        if seats is not None:  # table bots: the outcomes as arrays, no records
            codes = np.concatenate([np.zeros(0, dtype=np.int8)] + [
                played.games.outcome for played in play_tables(seats, game, game_seeds(seed, np.arange(games)).tolist(),
                                                               players.referee.move_timeout)])
            returns = RETURNS[Seat.BLIND][codes]
            count = Counter({o: n for o, n in zip(OUTCOMES, np.bincount(codes, minlength=len(OUTCOMES)).tolist())})
        else:
            seeds = [game_seed(seed, i) for i in range(games)]
            records = play_games(blind, sighted, game, seeds, players.referee.move_timeout)
            returns = np.array([r.blind_return for r in records], dtype=float)
            count = Counter(r.outcome for r in records)
            errors = tuple(Counter(r.error for r in records if r.error).most_common())
    finally:
        players.close()
    mean, half = mean_ci(returns)
    return MatchResult(blind_spec, sighted_spec, games,
                       count[Outcome.BLIND_WINS] + count[Outcome.SIGHTED_ILLEGAL] + count[Outcome.SIGHTED_FORFEITS],
                       count[Outcome.DRAW], count[Outcome.SIGHTED_WINS], count[Outcome.BLIND_ILLEGAL],
                       count[Outcome.BLIND_FORFEITS], mean, half, errors)
