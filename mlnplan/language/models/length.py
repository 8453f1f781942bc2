"""P(m | l), the length model of the alignment models: English command length given machine
string length (:class:`LengthModel`).

Example
-------
>>> lm = LengthModel.estimate([(2, 3, 1.0), (2, 4, 1.0)], estimate="original")
>>> round(math.exp(lm.log_prob(3, 2)), 6), lm.log_prob(5, 2)
(0.5, -inf)
"""

from __future__ import annotations

import math

__all__ = ["LengthModel", "LENGTH_ESTIMATES"]

#: How the length model is estimated: smoothed towards the pooled lengths, or as the released code.
LENGTH_ESTIMATES: tuple[str, ...] = ("smoothed", "original")


class LengthModel:
    """P(m | l): English length given machine length.

    ``estimate="original"`` is the released code's table: ``c(l, m) / c(l)``, 0 for an unseen
    ``(l, m)``, except 1 when ``m`` was seen with no ``l`` at all. ``estimate="smoothed"``
    (the default of this class) is:

    ``P(m | l) = (c(l, m) + alpha * q(m)) / (c(l) + alpha)``, where ``c`` are the weighted
    counts and ``q`` is the pooled length distribution mixed with a geometric tail
    (weight ``tail``) so every length has non-zero probability and ``q`` sums to one.

    Example
    -------
    >>> lm = LengthModel.estimate([(2, 3, 1.0), (2, 4, 1.0)], alpha=1.0, tail=0.05)
    >>> round(sum(math.exp(lm.log_prob(m, 2)) for m in range(1, 400)), 6)
    1.0
    """

    def __init__(self, counts: dict[int, dict[int, float]], pooled: dict[int, float], mean: float,
                 *, alpha: float, tail: float, estimate: str = "smoothed"):
        if estimate not in LENGTH_ESTIMATES:
            raise ValueError(f"length estimate must be one of {', '.join(LENGTH_ESTIMATES)}, not {estimate!r}")
        self.estimate = estimate
        self.counts = counts
        self.pooled = pooled
        self.mean = mean
        self.alpha = alpha
        self.tail = tail
        self._totals = {l: sum(row.values()) for l, row in counts.items()}
        self._pooled_total = sum(pooled.values())

    @classmethod
    def estimate(cls, triples, *, alpha: float = 1.0, tail: float = 0.05,
                 estimate: str = "smoothed") -> "LengthModel":
        """From ``(l, m, weight)`` triples."""
        counts: dict[int, dict[int, float]] = {}
        pooled: dict[int, float] = {}
        total = 0.0
        weighted_m = 0.0
        for l, m, w in triples:
            if w <= 0:
                continue
            m = int(m)
            row = counts.get(l)
            if row is None:
                row = counts[int(l)] = {}
            row[m] = row.get(m, 0.0) + w
            pooled[m] = pooled.get(m, 0.0) + w
            total += w
            weighted_m += w * m
        mean = weighted_m / total if total > 0 else 10.0
        return cls(counts, pooled, mean, alpha=alpha, tail=tail, estimate=estimate)

    def _q(self, m: int) -> float:
        p = 1.0 / max(self.mean, 1.0 + 1e-9)
        geom = p * (1.0 - p) ** (m - 1)
        emp = self.pooled.get(m, 0.0) / self._pooled_total if self._pooled_total > 0 else geom
        return (1.0 - self.tail) * emp + self.tail * geom

    def log_prob(self, m: int, l: int) -> float:
        """log P(m | l)."""
        if m < 1:
            return -math.inf
        if self.estimate == "original":
            # The released code (MTEMModule.primeMTModuleParameters, MTModule.computeNaturalCommandProb):
            # maximum likelihood c(l, m) / c(l); an unseen (l, m) has probability 0, except that a
            # command length m seen with no machine length at all gets probability 1 for every l.
            if self.pooled.get(m, 0.0) <= 0.0:
                return 0.0
            row = self.counts.get(l)
            c = row.get(m, 0.0) if row is not None else 0.0
            return math.log(c / self._totals[l]) if c > 0 else -math.inf
        q = self._q(m)
        row = self.counts.get(l)
        if row is None:
            return math.log(q)
        return math.log((row.get(m, 0.0) + self.alpha * q) / (self._totals[l] + self.alpha))

    def to_dict(self) -> dict:
        return {
            "counts": {str(l): {str(m): c for m, c in row.items()} for l, row in self.counts.items()},
            "pooled": {str(m): c for m, c in self.pooled.items()},
            "mean": self.mean, "alpha": self.alpha, "tail": self.tail, "estimate": self.estimate,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "LengthModel":
        counts = {int(l): {int(m): float(c) for m, c in row.items()} for l, row in d["counts"].items()}
        pooled = {int(m): float(c) for m, c in d["pooled"].items()}
        return cls(counts, pooled, float(d["mean"]), alpha=float(d["alpha"]), tail=float(d["tail"]),
                   estimate=d.get("estimate", "smoothed"))
