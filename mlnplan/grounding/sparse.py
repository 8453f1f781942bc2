"""Sparse evidence relations: per predicate, its atoms of each truth value as sorted id arrays.

The grounder's joins (:mod:`mlnplan.grounding.joins`) need, for a literal such as
``Friends(x, y)``, the variable tuples where the atom is (or is not) at some value. Read from the
dense evidence tensor that costs a pass over all N² atoms of the predicate and an N²-sized
boolean tensor per literal, even when the evidence holds a few thousand true atoms. Here every
predicate's atoms are split once per evidence array into four *classes*:

* ``TRUE`` (value 1), ``FALSE`` (value 0), ``UNKNOWN`` (``nan``), ``DEGREE`` (a fuzzy degree
  strictly between 0 and 1);

the largest class is left implicit (the predicate's *default*: ``FALSE`` for a closed predicate,
``UNKNOWN`` for an open one) and the others are sorted arrays of *local ids* (an atom's offset in
its predicate's row-major block, ``layout.span``). A relation over a literal is then built from
the explicit classes only; where it would be the default class it is kept as its complement (an
anti-join). The default is chosen from a strided sample of the predicate's values, so building an
index reads the evidence array once or twice per predicate (no sort, no N²-sized result); a wrong
guess only makes an explicit array bigger, never an answer different.

Shapes, for a predicate ``P`` with ``n = prod(shape)`` atoms: ``index[P].explicit[c]`` is an
int64 array (k_c,) of sorted local ids, ``sum(k_c) + count(default) == n``.

Example
-------
>>> import numpy as np
>>> from mlnplan.logic import MLN, Predicate, Argument
>>> from mlnplan.grounding.network import AtomLayout
>>> mln = MLN(predicates=(Predicate("F", (Argument("p"), Argument("p"))),),
...           domains=(("p", ("A", "B", "C")),))
>>> layout = AtomLayout.build(mln, {"p": ("A", "B", "C")})
>>> evidence = np.zeros(9); evidence[[1, 5]] = 1.0; evidence[7] = np.nan
>>> pe = EvidenceIndex(layout, evidence)["F"]
>>> pe.default == FALSE, pe.ids(TRUE).tolist(), pe.ids(UNKNOWN).tolist(), pe.count(FALSE)
(True, [1, 5], [7], 6)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

TRUE, FALSE, UNKNOWN, DEGREE = 0, 1, 2, 3
CLASSES = (TRUE, FALSE, UNKNOWN, DEGREE)
_SAMPLE = 4096  # values looked at to guess a predicate's default class


def classify(values: np.ndarray) -> np.ndarray:
    """The class code (``TRUE``, ``FALSE``, ``UNKNOWN``, ``DEGREE``) of every value."""
    out = np.full(values.shape, DEGREE, dtype=np.int8)
    out[values == 1.0] = TRUE
    out[values == 0.0] = FALSE
    out[np.isnan(values)] = UNKNOWN
    return out


def class_of(value: float) -> int:
    """The class of one evidence value (0.0, 1.0 or ``nan``; anything else is a degree)."""
    return int(classify(np.array([value], dtype=float))[0])


@dataclass(frozen=True, eq=False)
class PredicateEvidence:
    """One predicate's atoms by class (module docstring).

    Attributes
    ----------
    shape : tuple of int
        The predicate's argument domain sizes.
    size : int
        Its number of ground atoms.
    default : int
        The implicit class.
    explicit : dict
        ``{class: sorted local ids}`` for the other classes (absent: empty).
    """

    shape: tuple
    size: int
    default: int
    explicit: dict = field(repr=False)

    def ids(self, cls: int) -> np.ndarray | None:
        """Sorted local ids of class ``cls``; ``None`` for the default class (not listed)."""
        if cls == self.default:
            return None
        return self.explicit.get(cls, np.zeros(0, dtype=np.int64))

    def count(self, cls: int) -> int:
        if cls == self.default:
            return self.size - sum(int(a.shape[0]) for a in self.explicit.values())
        return len(self.explicit.get(cls, ()))


def _predicate_evidence(values: np.ndarray, shape: tuple) -> PredicateEvidence:
    n = int(values.shape[0])
    step = max(1, n // _SAMPLE)
    sample = classify(values[::step])
    default = int(np.bincount(sample, minlength=4).argmax()) if n else UNKNOWN
    if default == UNKNOWN:
        other = ~np.isnan(values)
    elif default == TRUE:
        other = values != 1.0
    elif default == FALSE:
        other = values != 0.0
    else:
        other = (values == 0.0) | (values == 1.0) | np.isnan(values)
    ids = np.flatnonzero(other).astype(np.int64)
    codes = classify(values[ids])
    explicit = {}
    for c in CLASSES:
        if c != default:
            sel = ids[codes == c]
            if sel.shape[0]:
                explicit[c] = sel
    return PredicateEvidence(shape=tuple(shape), size=n, default=default, explicit=explicit)


class EvidenceIndex:
    """The :class:`PredicateEvidence` of every predicate of one evidence array, built on first
    use and kept (``index[name]``). The array must not change while the index is in use."""

    def __init__(self, layout, evidence: np.ndarray):
        self.layout, self.evidence = layout, evidence
        self._cache: dict[str, PredicateEvidence] = {}

    def __getitem__(self, predicate: str) -> PredicateEvidence:
        pe = self._cache.get(predicate)
        if pe is None:
            start, stop = self.layout.span(predicate)
            pe = self._cache[predicate] = _predicate_evidence(
                self.evidence[start:stop], self.layout.shapes[predicate])
        return pe


__all__ = ["EvidenceIndex", "PredicateEvidence", "classify", "class_of", "TRUE", "FALSE",
           "UNKNOWN", "DEGREE", "CLASSES"]
