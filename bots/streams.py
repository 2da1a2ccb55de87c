"""The random numbers of a batch of seeded games, computed as arrays instead of one numpy
``Generator`` at a time.

:func:`bots.play.play_game` seeds every game with numpy — ``SeedSequence(seed).spawn(3)``, then
a ``PCG64`` generator for the env (through ``reset(seed=...)``) and one for each bot — which
costs more than the game itself. :func:`draws` computes, for a whole batch of game seeds at
once, the numbers those generators give in a game: the env's window placements
(``integers(n)``) and each bot's uniforms (``random()``). The fast runner plays exactly the
games ``play_game`` plays:

    >>> spots, blind, sighted = draws([7], n_spots=4)
    >>> blind[0][0] == np.random.default_rng(np.random.SeedSequence(7).spawn(3)[1]).random()
    True

It is numpy's SeedSequence (``numpy/random/bit_generator.pyx``), PCG64 (XSL-RR, 128-bit LCG),
``random()`` (53 high bits) and ``integers(n)`` (Lemire's method on 32-bit halves) written out
on uint32/uint64 arrays. numpy promises stable bit streams (NEP 19), not every ``Generator``
method's algorithm; the tests compare every draw with the installed numpy's, so a change there
would fail them rather than pass unnoticed.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

MOVES = 5
"""No seat moves more than five times in a game (nor sees more than five windows)."""

POOL = 4
MAX_SEED = 1 << 32 * POOL
"""Seeds below this (four 32-bit words) are computed here; play_game handles any other."""

_M32 = np.uint64(0xFFFFFFFF)
_U32, _U64 = np.uint32, np.uint64

# --- SeedSequence, vectorized over seeds ---------------------------------------------------

_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = _U32(0xCA01F9DD), _U32(0x4973F715)


def _hash_consts(n: int, init: int, mult: int) -> np.ndarray:
    """The (xor, multiply) constants of the first ``n`` hashmix calls, shape (n, 2, 1): the hash
    constant evolves the same way whatever the data, so it is precomputed."""
    out, h = [], init
    for _ in range(n):
        nxt = h * mult & 0xFFFFFFFF
        out.append(((h,), (nxt,)))
        h = nxt
    return np.array(out, dtype=np.uint32)


_MIX_CONSTS = _hash_consts(POOL + POOL * (POOL - 1) + POOL, _INIT_A, _MULT_A)
_STATE_CONSTS = _hash_consts(2 * POOL, _INIT_B, _MULT_B)


def _hashmix(values: np.ndarray, consts: np.ndarray) -> np.ndarray:
    """SeedSequence's hashmix of ``values[j]`` with the j-th hash constant of ``consts``."""
    v = (values ^ consts[:, 0]) * consts[:, 1]
    return v ^ (v >> _U32(16))


def _mix(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r = _MIX_L * x - _MIX_R * y
    return r ^ (r >> _U32(16))


def _pool(words: np.ndarray) -> np.ndarray:
    """SeedSequence's entropy pool from ``words`` (shape (POOL, n)): every word hashed in, then
    every word mixed into every other (one source word at a time)."""
    pool = _hashmix(words, _MIX_CONSTS[:POOL])
    k = POOL
    for src in range(POOL):
        dst = [d for d in range(POOL) if d != src]
        pool[dst] = _mix(pool[dst], _hashmix(pool[src], _MIX_CONSTS[k : k + len(dst)]))
        k += len(dst)
    return pool


# A spawned child's key is one more entropy word, mixed into each pool word; for keys 0, 1, 2
# (env, blind bot, sighted bot) the hashed words do not depend on the seed.
_SPAWN_KEYS = np.array([_hashmix(np.full((POOL, 1), key, dtype=np.uint32), _MIX_CONSTS[-POOL:])
                        for key in range(3)])


def _state(pool: np.ndarray, n64: int) -> np.ndarray:
    """``generate_state(n64, np.uint64)`` of pools shaped (..., POOL, n): (..., n64, n)."""
    idx = [i % POOL for i in range(2 * n64)]
    v = (pool[..., idx, :] ^ _STATE_CONSTS[: 2 * n64, 0]) * _STATE_CONSTS[: 2 * n64, 1]
    v = (v ^ (v >> _U32(16))).astype(np.uint64)
    return v[..., 0::2, :] | v[..., 1::2, :] << _U64(32)  # little-endian word pairs


def _words(seeds: Sequence[int] | np.ndarray) -> np.ndarray:
    """Seeds (Python ints, or a uint64 array) as little-endian 32-bit words, zero-padded to the
    pool size as SeedSequence pads them: shape (POOL, n). Seeds below 2**64 (a tournament's all
    are) go through uint64 arrays, larger ones through Python ints."""
    if not isinstance(seeds, np.ndarray):
        if max(seeds) >> 64:
            big = np.array(seeds, dtype=object)
            return np.array([big >> 32 * i & 0xFFFFFFFF for i in range(POOL)], dtype=object).astype(np.uint32)
        seeds = np.array(seeds, dtype=np.uint64)
    words = np.zeros((POOL, len(seeds)), dtype=np.uint32)
    words[0], words[1] = (seeds & _M32).astype(np.uint32), (seeds >> _U64(32)).astype(np.uint32)
    return words


# --- PCG64 on (high, low) uint64 pairs -----------------------------------------------------

_MULT = 0x2360ED051FC65DA44385DF649FCCF645
_MULT_HI, _MULT_LO = _U64(_MULT >> 64), _U64(_MULT & 0xFFFFFFFFFFFFFFFF)
_B0, _B1 = _MULT_LO & _M32, _MULT_LO >> _U64(32)


def _mulhi_mult_lo(a: np.ndarray) -> np.ndarray:
    """The high 64 bits of ``a * _MULT_LO`` (64x64-bit product, by 32-bit halves)."""
    a0, a1 = a & _M32, a >> _U64(32)
    p00, p01, p10, p11 = a0 * _B0, a0 * _B1, a1 * _B0, a1 * _B1
    mid = (p00 >> _U64(32)) + (p01 & _M32) + (p10 & _M32)
    return p11 + (p01 >> _U64(32)) + (p10 >> _U64(32)) + (mid >> _U64(32))


def _add(hi: np.ndarray, lo: np.ndarray, b_hi: np.ndarray, b_lo: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """128-bit addition modulo 2**128."""
    low = lo + b_lo
    return hi + b_hi + (low < lo), low


def _step(hi: np.ndarray, lo: np.ndarray, inc: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """One LCG step: state * _MULT + inc modulo 2**128."""
    return _add(_mulhi_mult_lo(lo) + hi * _MULT_LO + lo * _MULT_HI, lo * _MULT_LO, *inc)


def _output(hi: np.ndarray, lo: np.ndarray) -> np.ndarray:
    """XSL-RR: the two halves xor-ed, rotated right by the top six bits."""
    x, r = hi ^ lo, hi >> _U64(58)
    return x >> r | x << ((_U64(64) - r) & _U64(63))


def _pcg64(seed: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """PCG64 seeded as numpy seeds it from ``generate_state(4, np.uint64)`` (``seed``, shape
    (..., 4, n)): the first two words (high first) are the state, the last two the increment,
    which is made odd; from state 0 it steps, adds the seed and steps again."""
    s0, s1, s2, s3 = (seed[..., i, :] for i in range(4))
    inc = (s2 << _U64(1) | s3 >> _U64(63), s3 << _U64(1) | _U64(1))
    return *_step(*_add(*inc, s0, s1), inc), inc


def _outputs(hi: np.ndarray, lo: np.ndarray, inc: tuple, steps: int) -> tuple[np.ndarray, tuple]:
    """``steps`` 64-bit draws on a new last axis, and the state after them."""
    out = []
    for _ in range(steps):
        hi, lo = _step(hi, lo, inc)
        out.append(_output(hi, lo))
    return np.stack(out, axis=-1), (hi, lo)


def integers_from(bits: np.ndarray, more: Callable[[], np.ndarray], n: int, k: int = MOVES) -> np.ndarray:
    """Per row, the first ``k`` values of ``Generator.integers(n)`` from the row's 64-bit draws
    ``bits`` (shape (rows, m)); ``more()`` gives each row's next draw (shape (rows, 1)) when some
    row has not got enough.

    numpy's method (Lemire's) takes 32-bit words, the low half of a 64-bit draw and then its
    high half; a word gives ``word * n >> 32`` unless the low 32 bits of ``word * n`` are below
    ``2**32 % n``, when it is dropped and the next word tried. A one-value range draws nothing."""
    if n == 1:
        return np.zeros((len(bits), k), dtype=np.uint64)
    threshold = _U64((2**32 - n) % n)
    words = np.stack([bits & _M32, bits >> _U64(32)], axis=-1).reshape(len(bits), -1)
    while True:
        m = words * _U64(n)
        kept = (m & _M32) >= threshold
        if kept.sum(axis=1).min() >= k:
            break
        extra = more()  # a dropped word: p < 4e-9 a draw
        words = np.concatenate([words, extra & _M32, extra >> _U64(32)], axis=1)
    order = np.argsort(~kept, axis=-1, kind="stable")  # the kept words first, in order
    return np.take_along_axis(m >> _U64(32), order, axis=-1)[:, :k]


def draws(seeds: Sequence[int], n_spots: int) -> tuple[list[list[int]], list[list[float]], list[list[float]]]:
    """For each game seed, the first :data:`MOVES` draws its games make: the env's
    ``integers(n_spots)`` (window placements) and the blind and sighted bots' ``random()``,
    exactly as :func:`bots.play.seeds` and the env's ``reset(seed=...)`` seed them. Seeds must
    be ints in ``[0, MAX_SEED)``."""
    if any(not 0 <= s < MAX_SEED for s in seeds):
        raise ValueError(f"game seeds must be in [0, 2**{32 * POOL}) here")
    if not seeds:
        return [], [], []
    children = _mix(_pool(_words(seeds)), _SPAWN_KEYS)  # (3, POOL, n)
    env_seeds = _state(children[0], 1)[0] >> _U64(1)
    pools = np.stack([_pool(_words(env_seeds)), children[1], children[2]])
    hi, lo, inc = _pcg64(_state(pools, 4))
    bits, state = _outputs(hi, lo, inc, MOVES)  # (3, n, MOVES): env, blind, sighted
    uniforms = (bits[1:] >> _U64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)

    def more() -> np.ndarray:
        nonlocal state
        extra, state = _outputs(state[0], state[1], inc, 1)
        return extra[0]

    spots = integers_from(bits[0], more, n_spots)
    return spots.tolist(), uniforms[0].tolist(), uniforms[1].tolist()
