"""Statistics of a campaign: the success rate with binomial confidence bounds, quantiles of each metric."""

import math

import numpy as np

__all__ = ["binomial_interval", "lower_bound", "flights_needed", "quantiles", "QUANTILES"]

#: The quantiles reported of each metric.
QUANTILES = (0.05, 0.5, 0.95, 0.99)


def binomial_interval(successes, n, confidence=0.95, method="clopper-pearson"):
    """Two-sided confidence interval of a success probability from ``successes`` of ``n`` trials.

    Parameters
    ----------
    successes : int
        Successful trials (0 <= successes <= n).
    n : int
        Trials (>= 1).
    confidence : float
        Confidence level, in (0, 1).
    method : {"clopper-pearson", "wilson"}
        Clopper-Pearson (exact: Beta quantiles) or Wilson's score interval.

    Returns
    -------
    (float, float)
        Lower and upper bounds of the probability (-).
    """
    from scipy.stats import binomtest

    result = binomtest(int(successes), int(n)).proportion_ci(confidence, method="exact" if
                                                              method == "clopper-pearson" else "wilson")
    return float(result.low), float(result.high)


def lower_bound(successes, n, confidence=0.95):
    """One-sided Clopper-Pearson lower bound: the probability is >= it with ``confidence``.

    Parameters
    ----------
    successes : int
        Successful trials.
    n : int
        Trials (>= 1).
    confidence : float
        Confidence level, in (0, 1).

    Returns
    -------
    float
        ``Beta(1 - confidence; successes, n - successes + 1)`` quantile, 0 without a success (-).
    """
    from scipy.stats import beta

    if successes <= 0:
        return 0.0
    return float(beta.ppf(1.0 - confidence, successes, n - successes + 1))


def flights_needed(success_rate, confidence=0.95):
    """Fewest flights that, all successful, certify a success probability >= ``success_rate``.

    All n succeed: the one-sided bound is ``(1 - confidence)^(1/n)``, so
    ``n = ceil(ln(1 - confidence) / ln(success_rate))`` (for 99 % at 95 %: 299).

    Parameters
    ----------
    success_rate : float
        The success probability to certify, in (0, 1) (-).
    confidence : float
        Confidence level, in (0, 1).

    Returns
    -------
    int
        The number of flights.
    """
    return int(math.ceil(math.log(1.0 - confidence) / math.log(success_rate) - 1e-12))


def quantiles(values):
    """Quantiles, mean and maximum of the finite values of a metric.

    Parameters
    ----------
    values : array_like
        One value per flight (NaN where it has none).

    Returns
    -------
    dict
        ``q05``, ``q50``, ``q95``, ``q99``, ``mean``, ``max`` and ``count`` (finite values); None when there are none.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    out = {f"q{round(100 * q):02d}": (float(np.quantile(v, q)) if v.size else None) for q in QUANTILES}
    out.update(mean=float(v.mean()) if v.size else None, max=float(v.max()) if v.size else None, count=int(v.size))
    return out
