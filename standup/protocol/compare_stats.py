"""Confidence intervals for ``standup compare``: Student t for a mean over seeds, Wilson for a success rate."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats


def mean_interval(values, confidence: float) -> dict:
    """Mean of ``values`` and its two-sided Student-t interval, mean +- t_{(1+c)/2, n-1} s / sqrt(n)
    (s the sample standard deviation). n = 0: all None; n = 1: the mean, no interval (None)."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    n = len(x)
    if n == 0:
        return {"mean": None, "ci_low": None, "ci_high": None, "n": 0}
    mean = float(x.mean())
    if n == 1:
        return {"mean": mean, "ci_low": None, "ci_high": None, "n": 1}
    half = float(stats.t.ppf(0.5 + confidence / 2.0, n - 1) * x.std(ddof=1) / math.sqrt(n))
    return {"mean": mean, "ci_low": mean - half, "ci_high": mean + half, "n": n}


def wilson_interval(successes: int, trials: int, confidence: float) -> dict:
    """Success rate k/n and its Wilson score interval (sound at 0/n and n/n, unlike the normal one)."""
    if trials == 0:
        return {"rate": None, "ci_low": None, "ci_high": None, "n": 0}
    z = float(stats.norm.ppf(0.5 + confidence / 2.0))
    p = successes / trials
    denom = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return {"rate": p, "ci_low": max(0.0, centre - half), "ci_high": min(1.0, centre + half), "n": trials}
