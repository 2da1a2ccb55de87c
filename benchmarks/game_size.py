"""How big RBT's full game tree is per window: what a sequence-form equilibrium solver (an LP or
CFR+) would have to hold.

    python benchmarks/game_size.py [--windows 1x1,2x1,2x2,3x1,3x2,3x3]

It counts the terminal histories (every window drawn, every move, the blind seat's moves onto
cells it does not know to be occupied included; the sighted seat plays empty cells only, as its
other moves lose at once) and the decision nodes of each seat. A sequence-form payoff matrix has
one entry per terminal history. Counted by a memoised recursion on (position, cells the blind
seat knows to be occupied), which is all the rest of a history depends on for counting.
"""

from __future__ import annotations

import argparse

from rbt_arena.equilibrium.sequence_form import size
from rbt_arena.rules.game import Game, parse_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", default="1x1,2x1,2x2,3x1,3x2,3x3")
    parser.add_argument("--sighted-first", action="store_true", help="the sighted seat moves first")
    args = parser.parse_args()
    print(f"{'window':>6}  {'terminal histories':>20}  {'blind decision nodes':>21}  {'sighted decision nodes':>23}")
    for text in args.windows.split(","):
        leaves, blind_nodes, sighted_nodes = size(Game(parse_size(text), blind_first=not args.sighted_first))
        print(f"{text:>6}  {leaves:20,}  {blind_nodes:21,}  {sighted_nodes:23,}")


if __name__ == "__main__":
    main()
