"""``rbt match BLIND SIGHTED``: one pairing, played in this process, and a one-screen summary."""

from __future__ import annotations

import argparse

import bots
from bots.base import GameInfo
from bots.play import play_games
from tournaments.schedule import game_seed
from tournaments.stats import mean_ci


def load_for_seat(spec: str, seat: str) -> bots.Bot:
    """Load ``spec`` and check it can sit ``seat`` (a :class:`bots.BotLoadError` otherwise)."""
    bot = bots.load(spec)
    if seat not in bot.seats:
        raise bots.BotLoadError(f"bot {spec!r} cannot sit {seat}; it plays {', '.join(bot.seats)}")
    return bot


def run_match(args: argparse.Namespace) -> int:
    blind, sighted = load_for_seat(args.blind, "blind"), load_for_seat(args.sighted, "sighted")
    game = GameInfo(args.window, args.rotate, True)
    records = play_games(blind, sighted, game, [game_seed(args.seed, args.blind, args.sighted, i) for i in range(args.games)])
    returns = [r.blind_return for r in records]
    mean, half = mean_ci(returns)
    wins = sum(r == 1 for r in returns)
    losses = sum(r == -1 for r in returns)
    illegal = sum(r.reason == "illegal" for r in records)
    forfeits = sum(r.reason == "forfeit" for r in records)
    print(f"{args.blind} (blind) vs {args.sighted} (sighted), window {args.window[0]}x{args.window[1]}"
          f"{' rotate' if args.rotate else ''}, {args.games} games, seed {args.seed}")
    print(f"blind wins {wins}  draws {args.games - wins - losses}  sighted wins {losses}  "
          f"illegal moves {illegal}  forfeits {forfeits}")
    print(f"mean blind return {mean:+.3f} ± {half:.3f} (95% CI)")
    return 0
