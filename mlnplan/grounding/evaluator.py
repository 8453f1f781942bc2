"""Compiled, vectorised evaluation of quantifier-free formulas.

A formula template (free variables allowed, no quantifiers, no equalities) is compiled once into
a tree of numpy closures over a *slot* array: slot ``s`` is the ``s``-th distinct atom of the
formula, and ``values[..., s]`` its truth value. Every grounding of the template is then a row of
atom ids (one per slot), and evaluating all groundings in many worlds is one fancy-indexing step
followed by the closure tree.

The connectives are pracmln's FuzzyLogic, which coincide with classical logic on {0, 1}:
``not a = 1 - a``, ``a ^ b = min(a, b)``, ``a v b = max(a, b)``, ``a => b = max(1 - a, b)`` and
``a <=> b = min(max(1 - a, b), max(a, 1 - b))`` (the form pracmln's simplifier uses; its
``truth`` method's ``min(a, b)`` disagrees with classical logic on ``0 <=> 0`` and is not used).
So one evaluator serves both ``logic="fol"`` and ``logic="fuzzy"``.

The same tree also has an interval evaluation (lower and upper bound of the truth value given
bounds on every slot), used by the grounder to find groundings the evidence already decides.

Example
-------
>>> import numpy as np
>>> from mlnplan.logic import Atom, Implies, Variable
>>> x = Variable("x")
>>> c = compile_formula(Implies(Atom("S", (x,)), Atom("C", (x,))))
>>> c.evaluate(np.array([[1.0, 0.0], [0.0, 0.0]])).tolist()
[0.0, 1.0]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from mlnplan.errors import GroundingError
from mlnplan.logic.formulas import (
    And, Atom, Equals, Exists, Forall, Formula, Iff, Implies, Not, Or, Star, Truth,
)
from mlnplan.logic.terms import Constant


@dataclass(frozen=True, eq=False)
class CompiledFormula:
    """A quantifier-free formula compiled to a numpy function of its slot values.

    Attributes
    ----------
    formula : Formula
        The compiled formula.
    slots : tuple of Atom
        The distinct atoms of the formula, in order of first appearance.
    evaluate : callable
        ``evaluate(values)`` with ``values[..., n_slots]`` (floats in [0, 1]) returns the truth
        values, shape ``values.shape[:-1]``.
    """

    formula: Formula
    slots: tuple[Atom, ...]
    evaluate: Callable[[np.ndarray], np.ndarray] = field(repr=False)

    def bounds(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the truth value given per-slot bounds ``lo``, ``hi``."""
        slot_of = {a: i for i, a in enumerate(self.slots)}
        return _bounds(self.formula, slot_of, lo, hi)


def compile_formula(formula: Formula) -> CompiledFormula:
    """Compile a quantifier-free formula (after :func:`simplify_constants`).

    Raises
    ------
    GroundingError
        If the formula still contains a quantifier, ``*`` or an equality between variables.
    """
    slots: list[Atom] = []
    for a in formula.atoms():
        if a not in slots:
            slots.append(a)
    slot_of = {a: i for i, a in enumerate(slots)}
    return CompiledFormula(formula=formula, slots=tuple(slots), evaluate=_build(formula, slot_of))


def _build(f: Formula, slot_of: dict[Atom, int]) -> Callable[[np.ndarray], np.ndarray]:
    match f:
        case Atom():
            s = slot_of[f]
            return lambda v: v[..., s]
        case Truth(value):
            val = float(value)
            return lambda v: np.full(v.shape[:-1], val)
        case Not(child):
            g = _build(child, slot_of)
            return lambda v: 1.0 - g(v)
        case And(ops) | Or(ops):
            red = np.minimum if isinstance(f, And) else np.maximum
            literals = _literal_slots(ops, slot_of)
            if literals is not None and len(ops) > 2:
                # a conjunction / disjunction of (negated) atoms: one reduction over its slots,
                # not one numpy call per operand (a query "h1 v h2 v ... v h500")
                idx, negated = literals
                if not negated.any():
                    return lambda v: red.reduce(v[..., idx], axis=-1)
                return lambda v: red.reduce(np.where(negated, 1.0 - v[..., idx], v[..., idx]), axis=-1)
            gs = [_build(o, slot_of) for o in ops]

            def combine(v, gs=gs, red=red):
                out = gs[0](v)
                for g in gs[1:]:
                    out = red(out, g(v))
                return out

            return combine
        case Implies(a, c):
            ga, gc = _build(a, slot_of), _build(c, slot_of)
            return lambda v: np.maximum(1.0 - ga(v), gc(v))
        case Iff(a, b):
            ga, gb = _build(a, slot_of), _build(b, slot_of)

            def iff(v):
                x, y = ga(v), gb(v)
                return np.minimum(np.maximum(1.0 - x, y), np.maximum(x, 1.0 - y))

            return iff
        case _:
            raise GroundingError(f"cannot compile {type(f).__name__} (expand quantifiers and "
                                 "equalities first)")


def _literal_slots(ops, slot_of):
    """``(slot indices, negated mask)`` when every operand is an atom or a negated atom."""
    idx, neg = [], []
    for o in ops:
        match o:
            case Atom():
                idx.append(slot_of[o])
                neg.append(False)
            case Not(Atom() as a):
                idx.append(slot_of[a])
                neg.append(True)
            case _:
                return None
    return np.array(idx, dtype=np.int64), np.array(neg, dtype=bool)


def _bounds(f, slot_of, lo, hi):
    match f:
        case Atom():
            s = slot_of[f]
            return lo[..., s], hi[..., s]
        case Truth(value):
            c = np.full(lo.shape[:-1], float(value))
            return c, c
        case Not(child):
            a, b = _bounds(child, slot_of, lo, hi)
            return 1.0 - b, 1.0 - a
        case And(ops) | Or(ops):
            red = np.minimum if isinstance(f, And) else np.maximum
            l, h = _bounds(ops[0], slot_of, lo, hi)
            for o in ops[1:]:
                l2, h2 = _bounds(o, slot_of, lo, hi)
                l, h = red(l, l2), red(h, h2)
            return l, h
        case Implies(a, c):
            return _bounds(Or((Not(a), c)), slot_of, lo, hi)
        case Iff(a, b):
            return _bounds(And((Or((Not(a), b)), Or((a, Not(b))))), slot_of, lo, hi)
        case _:
            raise GroundingError(f"cannot bound {type(f).__name__}")


def simplify_constants(f: Formula) -> Formula:
    """Fold :class:`Truth` constants and equalities between constants.

    ``And`` with a false operand is false, true operands are dropped, and so on. A fuzzy constant
    (a degree strictly between 0 and 1) is kept as an operand.

    Example
    -------
    >>> from mlnplan.logic import Atom, Constant
    >>> simplify_constants(And((Truth(1.0), Atom("P", (Constant("A"),)))))
    Atom(predicate='P', args=(Constant(name='A'),))
    """
    match f:
        case Atom() | Truth():
            return f
        case Equals(l, r):
            if isinstance(l, Constant) and isinstance(r, Constant):
                return Truth(1.0 if l.name == r.name else 0.0)
            if l == r:
                return Truth(1.0)
            return f
        case Not(c):
            c = simplify_constants(c)
            if isinstance(c, Truth):
                return Truth(1.0 - c.value)
            if isinstance(c, Not):
                return c.child
            return Not(c)
        case And(ops) | Or(ops):
            is_and = isinstance(f, And)
            absorbing, neutral = (0.0, 1.0) if is_and else (1.0, 0.0)
            kept: list[Formula] = []
            degree = None
            for o in ops:
                o = simplify_constants(o)
                if isinstance(o, Truth):
                    if o.value == absorbing:
                        return Truth(absorbing)
                    if o.value != neutral:
                        degree = o.value if degree is None else (
                            min(degree, o.value) if is_and else max(degree, o.value))
                    continue
                if type(o) is type(f):  # flatten nested And/And, Or/Or
                    kept.extend(o.operands)
                else:
                    kept.append(o)
            if degree is not None:
                kept.append(Truth(degree))
            if not kept:
                return Truth(neutral)
            if len(kept) == 1:
                return kept[0]
            return type(f)(tuple(kept))
        case Implies(a, c):
            a, c = simplify_constants(a), simplify_constants(c)
            if isinstance(a, Truth) or isinstance(c, Truth):
                return simplify_constants(Or((Not(a), c)))
            return Implies(a, c)
        case Iff(a, b):
            a, b = simplify_constants(a), simplify_constants(b)
            if isinstance(a, Truth) and isinstance(b, Truth):
                x, y = a.value, b.value
                return Truth(min(max(1 - x, y), max(x, 1 - y)))
            for p, q in ((a, b), (b, a)):
                if isinstance(p, Truth) and p.value in (0.0, 1.0):
                    return q if p.value == 1.0 else simplify_constants(Not(q))
            return Iff(a, b)
        case Exists(vs, body) | Forall(vs, body):
            return type(f)(vs, simplify_constants(body))
        case Star():
            return f
        case _:
            raise GroundingError(f"unknown formula node {type(f).__name__}")


__all__ = ["CompiledFormula", "compile_formula", "simplify_constants"]
