"""How big RBT's full game tree is per window: what a sequence-form equilibrium solver (an LP or
CFR+) would have to hold.

    python benchmarks/game_size.py [--windows 1x1,2x1,2x2,3x1,3x2,3x3] [--sensing chosen] [--both-blind]
    python benchmarks/game_size.py --all-models      # every observation model, one table

It counts the terminal histories (every window drawn, every move, the blind seat's moves onto
cells it does not know to be occupied included; the sighted seat plays empty cells only, as its
other moves lose at once) and the decision nodes of each seat. A sequence-form payoff matrix has
one entry per terminal history. Counted by a memoised recursion on (position, cells the blind
seat knows to be occupied), which is all the rest of a history depends on for counting. With
``--sensing chosen`` a window is a decision of the blind seat (a decision node) rather than a
chance node, and with ``--both-blind`` the second seat is blind too (it plays any cell it does not
know to be taken): those are counted by :func:`rbt_arena.equilibrium.general_tree.general_size`,
which gives the paper's counts too.
"""

from __future__ import annotations

import argparse

from rbt_arena.equilibrium.general_tree import general_size
from rbt_arena.equilibrium.sequence_form import size
from rbt_arena.rules.game import Game, Sensing, parse_size

MODELS = (("random", False), ("chosen", False), ("random", True), ("chosen", True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", default="1x1,2x1,2x2,3x1,3x2,3x3")
    parser.add_argument("--sighted-first", action="store_true", help="the sighted seat moves first")
    parser.add_argument("--sensing", choices=["random", "chosen"], default="random")
    parser.add_argument("--both-blind", action="store_true", help="the second seat is blind too")
    parser.add_argument("--all-models", action="store_true", help="every sensing and seat setting")
    args = parser.parse_args()
    models = MODELS if args.all_models else ((args.sensing, args.both_blind),)
    print(f"{'window':>6}  {'sensing':>7}  {'second seat':>11}  {'terminal histories':>26}  "
          f"{'first seat decision nodes':>26}  {'second seat decision nodes':>26}")
    for text in args.windows.split(","):
        for sensing, both_blind in models:
            game = Game(parse_size(text), blind_first=not args.sighted_first, sensing=Sensing(sensing),
                        both_blind=both_blind)
            leaves, first, second = size(game) if game.paper_model else general_size(game)
            print(f"{text:>6}  {sensing:>7}  {'blind' if both_blind else 'sighted':>11}  {leaves:26,}  {first:26,}  "
                  f"{second:26,}")


if __name__ == "__main__":
    main()
