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
import sys
from functools import cache

from rbt_arena.game import Game, parse_size
from rbt_arena.positions import CELLS, CHILD, GOES_ON, RESULT, O


def counts(game: Game) -> tuple[int, int, int]:
    """(terminal histories, blind decision nodes, sighted decision nodes), blind moving first."""
    placements = game.placements

    @cache
    def blind(position: int, known: int) -> tuple[int, int, int]:
        leaves = blind_nodes = sighted_nodes = 0
        for cells in placements:  # a window is drawn, then the blind seat moves
            seen = known | sum(1 << c for c in cells if CELLS[position, c] == O)
            blind_nodes += 1
            for a in range(9):
                if seen >> a & 1:
                    continue  # known to be occupied: it never plays there
                if RESULT[position, a] != GOES_ON:
                    leaves += 1  # illegal, a win or a full board
                    continue
                lv, bn, sn = sighted(int(CHILD[position, a]), seen | 1 << a)
                leaves, blind_nodes, sighted_nodes = leaves + lv, blind_nodes + bn, sighted_nodes + sn
        return leaves, blind_nodes, sighted_nodes

    @cache
    def sighted(position: int, known: int) -> tuple[int, int, int]:
        leaves, blind_nodes, sighted_nodes = 0, 0, 1
        for c in range(9):
            if CELLS[position, c] != 0:
                continue
            if RESULT[position, c] != GOES_ON:
                leaves += 1
                continue
            lv, bn, sn = blind(int(CHILD[position, c]), known)
            leaves, blind_nodes, sighted_nodes = leaves + lv, blind_nodes + bn, sighted_nodes + sn
        return leaves, blind_nodes, sighted_nodes

    sys.setrecursionlimit(10_000)
    return blind(0, 0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", default="1x1,2x1,2x2,3x1,3x2,3x3")
    args = parser.parse_args()
    print(f"{'window':>6}  {'terminal histories':>20}  {'blind decision nodes':>21}  {'sighted decision nodes':>23}")
    for text in args.windows.split(","):
        leaves, blind_nodes, sighted_nodes = counts(Game(parse_size(text)))
        print(f"{text:>6}  {leaves:20,}  {blind_nodes:21,}  {sighted_nodes:23,}")


if __name__ == "__main__":
    main()
