"""Statistics both the benchmark (eval) and the model cards (export) quote."""

from __future__ import annotations

from scipy.stats import binomtest


def mcnemar(only_a: int, only_b: int) -> float:
    """Exact two-sided McNemar p-value for the discordant counts (1 when there are none)."""
    n = only_a + only_b
    return 1.0 if n == 0 else float(binomtest(only_a, n, 0.5).pvalue)
