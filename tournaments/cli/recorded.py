"""The commands that read recorded games: ``replay`` and ``playback``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from tournaments.cli import args as types
from tournaments.cli.args import Command
from tournaments.storage.paths import check_writable_dir

# --- rbt replay, rbt playback ------------------------------------------------------------


def _game_choice(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", help="a tournament store (.sqlite) or a game-history file (.json)")
    p.add_argument("--game", type=types.whole, metavar="ID", help="the game's id in the store")
    p.add_argument("--pairing", type=types.nonempty, metavar="BLIND,SIGHTED", help="the game's bots ...")
    p.add_argument("--index", type=types.whole, metavar="I", help="... and its index in that pairing")


def _chosen(args: argparse.Namespace) -> Any:
    from bots.loading import BotLoadError, split_specs
    from tournaments.storage.history import read

    pairing = None
    if args.pairing is not None:
        specs = split_specs(args.pairing)
        if len(specs) != 2:
            raise BotLoadError(f"--pairing takes two bot specs, BLIND,SIGHTED; got {args.pairing!r}")
        pairing = (specs[0], specs[1])
    return read(args.source, args.game, pairing, args.index)


def _add_replay(p: argparse.ArgumentParser) -> None:
    _game_choice(p)
    p.add_argument("--json", action="store_true", help="print the game in the game-history format")
    p.add_argument("--png", type=types.nonempty, metavar="FILE", help="draw a Fig. 1-style belief strip")
    p.add_argument("--ply", type=types.positive, help="the blind ply --png draws (default: the last)")


def _replay(args: argparse.Namespace) -> int:
    from tournaments.reports.replay import belief_png, text

    history = _chosen(args)
    if args.png:
        check_writable_dir(Path(args.png).resolve().parent, "the picture's")
        print(f"wrote {belief_png(history, Path(args.png), args.ply)}", file=sys.stderr)
    if args.json:
        print(json.dumps(history.to_dict()))
    elif not args.png:
        print(text(history))
    return 0


def _add_playback(p: argparse.ArgumentParser) -> None:
    _game_choice(p)
    p.add_argument("--bot", type=types.nonempty, required=True, help="the bot to feed the game to")
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind", help="its seat (default blind)")


def _playback(args: argparse.Namespace) -> int:
    from rbt_arena.rules.game import Seat
    from tournaments.running.match import load_for_seat
    from tournaments.running.playback import playback

    history = _chosen(args)
    seat = Seat.parse(args.seat)
    bot = load_for_seat(args.bot, seat.value, history.game)
    differences = playback(history, bot, seat)
    recorded = history.blind if seat is Seat.BLIND else history.sighted
    print(f"game {history.id if history.id is not None else '-'} ({history.blind} vs {history.sighted}), "
          f"{args.bot} as {seat.value} (recorded: {recorded}): "
          + (f"{len(differences)} ply(s) differ" if differences else "no ply differs"))
    for d in differences:
        print(f"  {d}")
    return 1 if differences else 0


COMMANDS: dict[str, Command] = {
    "replay": ("show a recorded game ply by ply, with the blind seat's exact belief", _add_replay, _replay),
    "playback": ("feed a recorded game to a bot: where would it now play differently?", _add_playback, _playback),
}
