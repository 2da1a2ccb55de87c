"""An independent expectimax over text boards, written without the package's tables."""

from __future__ import annotations

from functools import cache

LINES = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6)]



def won(board: str, mark: str) -> bool:
    return any(all(board[i] == mark for i in line) for line in LINES)


@cache
def brute_v(board: str, me: str) -> float:
    return max(brute_q(board, me, a) for a in range(9))


@cache
def brute_q(board: str, me: str, a: int) -> float:
    if board[a] != ".":
        return -1.0
    them = "O" if me == "X" else "X"
    after = board[:a] + me + board[a + 1 :]
    if won(after, me):
        return 1.0
    empty = [i for i, ch in enumerate(after) if ch == "."]
    if not empty:
        return 0.0
    total = 0.0
    for b in empty:
        reply = after[:b] + them + after[b + 1 :]
        if won(reply, them):
            total -= 1.0
        elif "." not in reply:
            total += 0.0
        else:
            total += brute_v(reply, me)
    return total / len(empty)


