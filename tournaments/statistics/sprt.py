"""The sequential probability ratio test on paired games, with pentanomial statistics.

A *pair* is two games on the same seed whose difference measures NEW against BASE: NEW and BASE
each against the same opponent in the same seat (or, head to head, NEW and BASE with seats
swapped). Its score for NEW is ``1 + score(NEW's game) − score(BASE's game)`` in the first case
and NEW's total in the second: one of 0, ½, 1, 1½, 2, counted in five bins (the pentanomial
counts, fastchess's ``Ptnml(0-2)``). Pairs are the independent unit; the two games of a pair are
not, which is why trinomial statistics (games as if independent) misstate the variance.

The model is **normalized Elo** (Van den Bergh, "Comments on normalized Elo"; fastchess's and
fishtest's default): the hypotheses are about t = (μ − ½)/σ, the pair score's mean over its
standard deviation (per pair score ÷ 2), so elo0 and elo1 mean the same sensitivity whatever the
draw rate, which in RBT varies from almost none (blind against random) to almost all (pairs of
similar bots on the same seeds). The log-likelihood ratio is the generalised one: the data's
likelihood under the most likely pentanomial distribution with t = t1 over that with t = t0.

    >>> s = Sprt(elo0=0, elo1=5, alpha=0.05, beta=0.05)
    >>> round(s.lower, 3), round(s.upper, 3)
    (-2.944, 2.944)
    >>> round(s.llr([10, 40, 500, 120, 30]), 2)   # 700 pairs, NEW ahead by 0.086 a game
    3.32
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from rbt_arena.errors import InvalidValue

SCORES = (0.0, 0.25, 0.5, 0.75, 1.0)
"""Each pentanomial bin's score per game (the pair's score over 2)."""
NELO = 800 / math.log(10)
"""Normalized Elo per unit of t, per game (so t per pair is √2 · nElo / NELO)."""
_ZERO = 1e-3  # an empty bin counts this much, so that logarithms stay finite (fastchess does the same)


def _moments(p: Sequence[float]) -> tuple[float, float]:
    mu = sum(a * q for a, q in zip(SCORES, p))
    return mu, sum(q * (a - mu) ** 2 for a, q in zip(SCORES, p))


def _theta(terms: list[tuple[float, float]], lo: float, hi: float) -> float:
    """The zero of g(θ) = Σ p̂ φ / (1 + θ φ) on (lo, hi), where g falls from +∞ to −∞: Newton's
    method, kept inside a shrinking bracket (a bisection step whenever Newton would leave it)."""
    theta = 0.0 if lo < 0 < hi else (lo + hi) / 2
    for _ in range(100):
        g = sum(q * f / (1 + theta * f) for q, f in terms)
        if g > 0:
            lo = theta
        else:
            hi = theta
        slope = -sum(q * f * f / (1 + theta * f) ** 2 for q, f in terms)
        step = theta - g / slope if slope < 0 else (lo + hi) / 2
        new = step if lo < step < hi else (lo + hi) / 2
        if abs(new - theta) < 1e-14 * max(1.0, abs(theta)):
            return new
        theta = new
    return theta


def most_likely(observed: Sequence[float], t: float) -> list[float] | None:
    """The pentanomial distribution p with (μ − ½)/σ = t that maximises Σ p̂ log p for the
    observed frequencies p̂ (all positive), by the fixed-point iteration of Van den Bergh's
    section 4.1: linearise the constraint around the current p, solve for its multiplier θ,
    p_i = p̂_i / (1 + θ φ_i). None if the constraint cannot be met near p̂."""
    p = [1 / len(observed)] * len(observed)
    for _start in range(2):
        mu, var = _moments(p)
        sigma = math.sqrt(var)
        phi = [a - 0.5 - 0.5 * t * sigma * (1 + ((a - mu) / sigma) ** 2) for a in SCORES]
        if min(phi) < 0 < max(phi):
            break
        p = list(observed)  # fastchess's fallback start
    else:
        return None
    for _ in range(100):
        mu, var = _moments(p)
        sigma = math.sqrt(var)
        phi = [a - 0.5 - 0.5 * t * sigma * (1 + ((a - mu) / sigma) ** 2) for a in SCORES]
        lo, hi = -1 / max(phi), -1 / min(phi)
        # Σ p̂ φ/(1 + θφ) falls as θ grows: find its zero in the interval where every 1 + θφ > 0.
        theta = _theta(list(zip(observed, phi)), lo, hi)
        new = [q / (1 + theta * f) for q, f in zip(observed, phi)]
        total = sum(new)
        new = [q / total for q in new]
        if max(abs(a - b) for a, b in zip(new, p)) < 1e-12:
            return new
        p = new
    return p


@dataclass(frozen=True)
class Sprt:
    """A test of H0: nElo ≤ elo0 against H1: nElo ≥ elo1 with error rates alpha and beta."""

    elo0: float = 0.0
    elo1: float = 5.0
    alpha: float = 0.05
    beta: float = 0.05

    def __post_init__(self) -> None:
        for name in ("elo0", "elo1", "alpha", "beta"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidValue(f"{name} must be a finite number, got {value!r}")
        if self.elo0 >= self.elo1:
            raise InvalidValue(f"elo0 must be below elo1, got elo0={self.elo0:g} and elo1={self.elo1:g}")
        for name in ("alpha", "beta"):
            if not 0 < getattr(self, name) < 1:
                raise InvalidValue(f"{name} must be between 0 and 1 (exclusive), got {getattr(self, name):g}")
        if self.alpha + self.beta >= 1:
            raise InvalidValue(f"alpha + beta must be below 1, got {self.alpha + self.beta:g}")

    @property
    def lower(self) -> float:
        """Accept H0 at or below this LLR: ln(β / (1 − α))."""
        return math.log(self.beta / (1 - self.alpha))

    @property
    def upper(self) -> float:
        """Accept H1 at or above this LLR: ln((1 − β) / α)."""
        return math.log((1 - self.beta) / self.alpha)

    def llr(self, penta: Sequence[int]) -> float:
        """The generalised log-likelihood ratio of the pentanomial counts (0 with no pairs)."""
        n = sum(penta)
        if n == 0:
            return 0.0
        counts = [c if c > 0 else _ZERO for c in penta]
        total = sum(counts)
        observed = [c / total for c in counts]
        t0, t1 = (math.sqrt(2) * e / NELO for e in (self.elo0, self.elo1))
        p0, p1 = most_likely(observed, t0), most_likely(observed, t1)
        if p0 is None or p1 is None:
            return 0.0
        return total * sum(q * (math.log(b) - math.log(a)) for q, a, b in zip(observed, p0, p1))

    def decision(self, llr: float) -> str:
        """``"H1"``, ``"H0"`` or ``"inconclusive"`` (keep going)."""
        return "H1" if llr >= self.upper else "H0" if llr <= self.lower else "inconclusive"


@dataclass(frozen=True)
class Estimate:
    """What the pairs say: the score difference per game, Elo and normalized Elo, with 95 %
    intervals from the pentanomial variance, and the likelihood of superiority."""

    pairs: int
    score_difference: float
    score_difference_ci95: float
    elo: float
    elo_ci95: tuple[float, float]
    nelo: float
    nelo_ci95: float
    los: float


def _elo(score: float) -> float:
    score = min(max(score, 1e-9), 1 - 1e-9)  # all wins or all losses: large and finite, never inf
    return -400 * math.log10(1 / score - 1)


def estimate(penta: Sequence[int]) -> Estimate:
    """Elo and friends from pentanomial counts (zero spread where there are no pairs)."""
    n = sum(penta)
    if n == 0:
        return Estimate(0, 0.0, 0.0, 0.0, (0.0, 0.0), 0.0, 0.0, 0.5)
    p = [c / n for c in penta]
    mu, var = _moments(p)
    half = 1.959963984540054 * math.sqrt(var / n)  # of the mean score per game
    sigma_game = math.sqrt(2 * var)  # the pair's spread, per game
    nelo = (mu - 0.5) / sigma_game * NELO if sigma_game > 0 else 0.0
    nelo_half = half / sigma_game * NELO if sigma_game > 0 else 0.0
    z = (mu - 0.5) / math.sqrt(var / n) if var > 0 else (math.inf if mu > 0.5 else -math.inf if mu < 0.5 else 0.0)
    los = 0.5 * (1 + math.erf(z / math.sqrt(2))) if math.isfinite(z) else (1.0 if z > 0 else 0.0)
    return Estimate(n, 2 * mu - 1, 2 * half, _elo(mu), (_elo(mu - half), _elo(mu + half)), nelo, nelo_half, los)


__all__ = ["NELO", "SCORES", "Estimate", "Sprt", "estimate", "most_likely"]
