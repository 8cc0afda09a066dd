"""Intervals and paired tests, one definition each (Wilson for rates, bootstrap for means)."""

from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial rate."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # at k = 0 (k = n) the bound is 0 (1) exactly; rounding leaves about 1e-18 off it, so an interval would not contain k / n
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def bootstrap_mean(values: np.ndarray, n_boot: int = 10_000, seed: int = 0, level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean (fixed seed: the same data give the same interval)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(n_boot, x.size))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, 1 - (1 - level) / 2])
    return (float(lo), float(hi))


def _binom_half_pmf(k: int, n: int) -> float:
    return math.comb(n, k) / 2**n  # exact integers, one rounding


def mcnemar_exact(b: int, c: int) -> float:
    """Exact two-sided McNemar test of paired binary outcomes: b, c are the discordant pair counts (A
    succeeds and B fails, and the reverse). Under H0 b ~ Binomial(b + c, 1/2); p = min(1, 2 P(X <= min(b, c)))."""
    n = b + c
    if n == 0:
        return 1.0
    k = min(b, c)
    return min(1.0, 2.0 * sum(_binom_half_pmf(i, n) for i in range(k + 1)))


def mcnemar_midp(b: int, c: int) -> float:
    """Mid-p McNemar (Fagerland et al. 2013): the exact p less the probability of the observed table,
    p = 2 P(X <= min(b, c)) - P(X = min(b, c)); closer to nominal size than the conservative exact test."""
    n = b + c
    if n == 0:
        return 1.0
    k = min(b, c)
    return min(1.0, 2.0 * sum(_binom_half_pmf(i, n) for i in range(k + 1)) - _binom_half_pmf(k, n))


def discordant(a: np.ndarray, b: np.ndarray) -> tuple[int, int]:
    """Paired successes a, b (same trial seeds, same order) -> (a only, b only)."""
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    return int(np.sum(a & ~b)), int(np.sum(~a & b))


def wilcoxon_paired(a: np.ndarray, b: np.ndarray, zero_below: float = 0.0) -> tuple[float, int]:
    """Wilcoxon signed-rank test of paired values a - b (scipy.stats.wilcoxon, two-sided, zero differences
    dropped, exact distribution for small samples without ties). |a - b| <= zero_below counts as zero (a
    measurement's resolution). Returns (p, number of non-zero pairs); p is nan with no non-zero difference."""
    from scipy.stats import wilcoxon

    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d = d[np.isfinite(d)]
    d[np.abs(d) <= zero_below] = 0.0
    nz = int(np.count_nonzero(d))
    if nz == 0:
        return (float("nan"), 0)
    return (float(wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue), nz)
