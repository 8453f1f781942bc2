"""Numerically stable log-sum-exp and softmax: the one place the package normalises
exponentials outside a ground network's enumeration.

Exact inference (:mod:`mlnplan.inference.block_exact`) and the applications' planners (the
RSS 2015 Boltzmann policy, :mod:`mlnplan.rewards.behaviour`, which is value iteration, not MLN
inference) share these two functions instead of each writing its own.

Example
-------
>>> import numpy as np
>>> round(float(logsumexp(np.array([1000.0, 1000.0]))) - 1000.0, 6)
0.693147
>>> softmax(np.array([[0.0, np.log(3.0)], [-np.inf, 0.0]])).round(6).tolist()
[[0.25, 0.75], [0.0, 1.0]]
"""

from __future__ import annotations

import numpy as np

__all__ = ["logsumexp", "softmax"]


def logsumexp(x, axis: int = -1) -> np.ndarray:
    """``log(sum(exp(x), axis))`` without overflow; ``-inf`` where every entry is ``-inf``.

    Parameters
    ----------
    x : array_like of float
    axis : int
        The axis summed over (removed from the result).
    """
    x = np.asarray(x, dtype=float)
    top = np.max(x, axis=axis, keepdims=True)
    safe = np.where(np.isfinite(top), top, 0.0)  # an all -inf (or +inf) slice: no NaN from inf - inf
    with np.errstate(divide="ignore"):
        out = np.log(np.sum(np.exp(x - safe), axis=axis, keepdims=True)) + safe
    return np.squeeze(out, axis=axis)


def softmax(x, axis: int = -1) -> np.ndarray:
    """``exp(x) / sum(exp(x), axis)`` along ``axis``, stable (``x - logsumexp(x)``)."""
    x = np.asarray(x, dtype=float)
    return np.exp(x - np.expand_dims(logsumexp(x, axis=axis), axis))
