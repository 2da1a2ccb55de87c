"""Replays one game in its own process, printing the seat before each bot call, so that a game
that kills its process can be blamed on the right bot. Used by :mod:`tournaments.running.runner`."""

from __future__ import annotations

import json
import sys

from rbt_arena.rules.game import Game
from tournaments.running.players import Referee
from tournaments.running.runner import play_task
from tournaments.running.schedule import GameTask


def main() -> None:
    payload = json.loads(sys.stdin.read())
    row = play_task(GameTask(**payload["task"]), Game.from_dict(payload["game"]), Referee.from_dict(payload["referee"]),
                    on_move=lambda seat: print(seat, flush=True))
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
