"""A direct implementation of RBT's exact solve and exact evaluation: the baseline of
``benchmarks/exact_engine.py`` and an independent oracle for the tests.

Memoised recursion over beliefs held as Python dicts ``{board: probability}``, boards as 9-char
strings, the sighted seat uniform over empty cells, no symmetry merging, no numpy, nothing from
RBT Arena. The blind seat is X and moves first.

    python benchmarks/direct.py solve 2x2
    python benchmarks/direct.py evaluate qmix 2x2      # or maxbelief:ties=sample
"""

from __future__ import annotations

import sys
from functools import cache

LINES = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6)]


@cache
def wins(b: str, m: str) -> bool:
    return any(b[i] == b[j] == b[k] == m for i, j, k in LINES)


def put(b: str, c: int, m: str) -> str:
    return b[:c] + m + b[c + 1:]


def placements(rows: int, cols: int) -> list[tuple[int, ...]]:
    return [tuple(3 * r + c for r in range(r0, r0 + rows) for c in range(c0, c0 + cols))
            for r0 in range(4 - rows) for c0 in range(4 - cols)]


def step(belief: dict[str, float], a: int) -> tuple[list[float], dict[str, float]]:
    """Blind move ``a`` then a uniform reply: [win, draw, loss, illegal] mass and the boards the
    game goes on from (unnormalised)."""
    ends, after = [0.0, 0.0, 0.0, 0.0], dict[str, float]()
    for b, p in belief.items():
        if b[a] != ".":
            ends[3] += p
            continue
        b = put(b, a, "X")
        if wins(b, "X"):
            ends[0] += p
            continue
        empty = [c for c in range(9) if b[c] == "."]
        if not empty:
            ends[1] += p
            continue
        for c in empty:
            b2, q = put(b, c, "O"), p / len(empty)
            if wins(b2, "O"):
                ends[2] += q
            elif "." not in b2:
                ends[1] += q
            else:
                after[b2] = after.get(b2, 0.0) + q
    return ends, after


def windows(after: dict[str, float], places: list[tuple[int, ...]]):
    """Every (probability, normalised belief, cells seen to hold O) a window can leave."""
    for w in places:
        groups: dict[str, dict[str, float]] = {}
        for b, p in after.items():
            groups.setdefault("".join(b[i] for i in w), {})[b] = p
        for shown, g in groups.items():
            mass = sum(g.values())
            yield mass / len(places), {b: p / mass for b, p in g.items()}, {c for c, m in zip(w, shown) if m == "O"}


def key(belief: dict[str, float]) -> tuple:
    return tuple(sorted((b, round(p, 12)) for b, p in belief.items()))


def solve(places: list[tuple[int, ...]]) -> float:
    memo: dict[tuple, float] = {}

    def value(belief: dict[str, float]) -> float:
        k = key(belief)
        if k not in memo:
            best = -1.0
            for a in range(9):
                ends, after = step(belief, a)
                best = max(best, ends[0] - ends[2] - ends[3] + sum(m * value(c) for m, c, _ in windows(after, places)))
            memo[k] = best
        return memo[k]

    return sum(m * value(c) for m, c, _ in windows({"." * 9: 1.0}, places))


@cache
def q(b: str) -> tuple[float, ...]:
    """Fully observable Q(b, a) of X to move against the uniform reply (−1: occupied)."""
    out = []
    for a in range(9):
        ends, after = step({b: 1.0}, a)
        out.append(ends[0] - ends[2] - ends[3] + sum(p * max(q(c)) for c, p in after.items()))
    return tuple(out)


def qmix(belief: dict[str, float], allowed: list[int]) -> list[float]:
    mixed = [sum(p * q(b)[a] for b, p in belief.items()) for a in allowed]
    top = [a for a, v in zip(allowed, mixed) if v >= max(mixed) - 1e-9]
    return [1 / len(top) if a in top else 0.0 for a in range(9)]


def maxbelief_sample(belief: dict[str, float], allowed: list[int]) -> list[float]:
    high = max(belief.values())
    tops = [b for b, p in belief.items() if p >= high - 1e-9]
    probs = [0.0] * 9
    for b in tops:
        moves = [a for a in allowed if q(b)[a] >= max(q(b)[c] for c in allowed) - 1e-9]
        for a in moves:
            probs[a] += 1 / len(moves) / len(tops)
    return probs


def evaluate(policy, places: list[tuple[int, ...]]) -> list[float]:
    """[win, draw, loss, illegal] of the blind ``policy(belief, allowed cells)``."""
    memo: dict[tuple, list[float]] = {}

    def outcome(belief: dict[str, float], known: frozenset) -> list[float]:
        k = (key(belief), known)
        if k not in memo:
            total = [0.0, 0.0, 0.0, 0.0]
            for a, pa in enumerate(policy(belief, [c for c in range(9) if c not in known])):
                if pa > 0:
                    ends, after = step(belief, a)
                    for m, child, seen in windows(after, places):
                        rest = outcome(child, known | {a} | seen)
                        ends = [e + m * r for e, r in zip(ends, rest)]
                    total = [t + pa * e for t, e in zip(total, ends)]
            memo[k] = total
        return memo[k]

    total = [0.0, 0.0, 0.0, 0.0]
    for m, child, seen in windows({"." * 9: 1.0}, places):
        total = [t + m * x for t, x in zip(total, outcome(child, frozenset(seen)))]
    return total


def main() -> None:
    kind, *rest = sys.argv[1:]
    rows, cols = map(int, rest[-1].split("x"))
    if kind == "solve":
        print(f"{solve(placements(rows, cols)):.12f}")
    else:
        policy = {"qmix": qmix, "maxbelief:ties=sample": maxbelief_sample}[rest[0]]
        win, draw, loss, illegal = evaluate(policy, placements(rows, cols))
        print(f"{win - loss - illegal:.12f} win {win:.12f} draw {draw:.12f} loss {loss:.12f} illegal {illegal:.12f}")


if __name__ == "__main__":
    main()
