"""Statistics for tournament tables: Wilson intervals, mean CIs, and a seat-aware Elo fit.

    >>> lo, hi = wilson(8, 10)
    >>> round(lo, 3), round(hi, 3)
    (0.49, 0.943)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Z95 = 1.959963984540054
ELO_K = math.log(10) / 400  # logistic slope per Elo point


def wilson(successes: float, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (0, 1 for n = 0)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # At p = 0 or 1 the bound is exactly 0 or 1; rounding would leave it a hair inside.
    lo = 0.0 if successes <= 0 else max(0.0, centre - half)
    hi = 1.0 if successes >= n else min(1.0, centre + half)
    return lo, hi


def mean_ci(values: Sequence[float] | np.ndarray, z: float = Z95) -> tuple[float, float]:
    """Mean and the half-width of its normal-approximation 95 % interval."""
    arr = np.asarray(values, dtype=float)
    if len(arr) == 0:
        return 0.0, 0.0
    if len(arr) == 1:
        return float(arr[0]), 0.0
    return float(arr.mean()), float(z * arr.std(ddof=1) / math.sqrt(len(arr)))


@dataclass
class EloFit:
    """Ratings (mean 0 before the 1500 offset) with standard errors, and the blind-seat term."""

    bots: list[str]
    elo: dict[str, float]
    elo_se: dict[str, float]
    blind_advantage: float
    blind_advantage_se: float


def fit_elo(
    pairings: Sequence[tuple[str, str, int, float]],
    bots: Sequence[str] | None = None,
    prior_sd: float | None = 600.0,
    offset: float = 1500.0,
) -> EloFit:
    """Fit P(blind i scores against sighted j) = σ(k·(r_i − r_j + h)) by maximum likelihood.

    ``pairings`` are ``(blind, sighted, games, blind_score)`` with score = wins + draws/2. ``h`` is
    the blind-seat term. ``prior_sd`` (Elo points) adds a Gaussian prior on every rating and on
    ``h`` so that a bot that never loses still gets a finite rating; ``None`` is the plain MLE with
    ratings summing to zero.
    """
    names = list(bots) if bots is not None else sorted({p[0] for p in pairings} | {p[1] for p in pairings})
    index = {b: i for i, b in enumerate(names)}
    n = len(names)
    rows, counts, scores = [], [], []
    for blind, sighted, games, score in pairings:
        if games == 0:
            continue
        x = np.zeros(n + 1)
        x[index[blind]] += 1
        x[index[sighted]] -= 1
        x[n] = 1
        rows.append(x)
        counts.append(games)
        scores.append(score)
    X, N, S = np.array(rows).reshape(-1, n + 1), np.array(counts, float), np.array(scores, float)
    prec = np.zeros(n + 1) if prior_sd is None else np.full(n + 1, 1 / prior_sd**2)
    theta = np.zeros(n + 1)
    cov = np.zeros((n + 1, n + 1))
    for _ in range(100):
        p = 1 / (1 + np.exp(-ELO_K * (X @ theta)))
        grad = ELO_K * X.T @ (S - N * p) - prec * theta
        info = ELO_K**2 * (X.T * (N * p * (1 - p))) @ X + np.diag(prec)
        cov = np.linalg.pinv(info)
        step = cov @ grad
        theta = theta + step
        if np.abs(step).max() < 1e-9:
            break
    # Only differences of ratings are identified: report them about their mean, with the
    # covariance projected onto that sum-zero subspace (the prior's pull on the mean drops out).
    theta[:n] -= theta[:n].mean()
    proj = np.eye(n + 1)
    proj[:n, :n] -= 1.0 / n
    cov = proj @ cov @ proj.T
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    return EloFit(
        names,
        {b: float(offset + theta[i]) for b, i in index.items()},
        {b: float(se[i]) for b, i in index.items()},
        float(theta[n]),
        float(se[n]),
    )
