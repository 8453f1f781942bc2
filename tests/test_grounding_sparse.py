"""The sparse evidence relations and the join over them (grounding/sparse.py, grounding/joins.py).

The oracle is the grounder without its join: ``ground(..., simplify=False)`` keeps every
grounding, and the ones a sparse join must keep are exactly those whose truth the evidence does
not fix (interval bounds with unknown atoms in [0, 1]). Random models with constants, repeated
variables, hard formulas, fuzzy degrees and both world assumptions are compared that way, with
the join's thresholds at their defaults and forced to the other code paths.
"""

import numpy as np
import pytest

from mlnplan.grounding import ground, joins
from mlnplan.grounding.network import AtomLayout
from mlnplan.grounding.sparse import DEGREE, FALSE, TRUE, UNKNOWN, EvidenceIndex
from mlnplan.logic import Constant
from test_inference_models import (
    MLN, And, Database, GroundAtom, Iff, Implies, Not, Or, Variable, atom, hard, pred, soft,
)

z = Variable("z")
PEOPLE = ("A", "B", "C", "D")


def _formulas():
    x, y = Variable("x"), Variable("y")
    F = lambda a, b: atom("F", a, b)  # noqa: E731
    S = lambda a: atom("S", a)  # noqa: E731
    return [
        soft(Implies(And((F("x", "y"), F("y", "z"))), F("x", "z")), 0.7),
        soft(Implies(F("x", "y"), Iff(S("x"), S("y"))), 1.1),
        soft(Or((Not(F("x", "x")), S("x"))), -0.4),
        soft(And((F("x", "B"), Not(S("x")))), 0.9),
        soft(Implies(And((S("x"), F("x", "y"))), Or((S("y"), F("y", "x")))), 1.3),
        hard(Or((Not(F("x", "y")), S("y"), S("x")))),
        soft(And((F("x", "y"), F("y", "x"), S("y"))), 0.5),
    ]


def _model():
    return MLN(predicates=(pred("S", "p"), pred("F", "p", "p")), domains=(("p", PEOPLE),),
               formulas=tuple(_formulas()))


def _random_db(rng, *, fuzzy):
    evidence = []
    for a in PEOPLE:
        r = rng.random()
        if r < 0.4:
            evidence.append((GroundAtom("S", (a,)), float(rng.integers(0, 2))))
        for b in PEOPLE:
            r = rng.random()
            if r < 0.35:
                evidence.append((GroundAtom("F", (a, b)), 1.0))
            elif r < 0.55:
                evidence.append((GroundAtom("F", (a, b)), 0.0))
            elif fuzzy and r < 0.65:
                evidence.append((GroundAtom("F", (a, b)), float(rng.choice([0.3, 0.8]))))
    return Database(evidence=tuple(evidence))


def _undecided_oracle(net_full, evidence):
    """{(template, bindings row): atom ids} of the groundings the evidence leaves undecided."""
    out = {}
    for g in net_full.groups:
        ev = evidence[g.atoms]
        unknown = np.isnan(ev)
        lo, hi = g.compiled.bounds(np.where(unknown, 0.0, ev), np.where(unknown, 1.0, ev))
        for k in np.flatnonzero(lo != hi):
            out[(g.template, tuple(g.bindings[k]))] = tuple(g.atoms[k])
    return out


def _kept(net):
    return {(g.template, tuple(g.bindings[k])): tuple(g.atoms[k])
            for g in net.groups for k in range(g.n_groundings)}


@pytest.mark.parametrize("paths", ["default", "filters", "tables", "search"])
def test_sparse_join_keeps_exactly_the_undecided_groundings(monkeypatch, paths):
    if paths == "filters":  # negative relations never listed: anti-joins and chunk filters
        monkeypatch.setattr(joins, "DENSE_LIMIT", 0)
    elif paths == "tables":
        monkeypatch.setattr(joins, "_TABLE_LIMIT", 1 << 30)
    elif paths == "search":  # membership by binary search only
        monkeypatch.setattr(joins, "_TABLE_LIMIT", 0)
    mln = _model()
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(24):
        fuzzy = trial % 3 == 2
        evidence = _random_db(rng, fuzzy=fuzzy)
        cw = (None, False, True)[trial % 3]
        kw = dict(queries=("S",), closed_world=cw, logic="fuzzy" if fuzzy else "fol")
        try:
            net = ground(mln, evidence, **kw)
        except Exception as e:  # a random evidence may break the hard formula
            from mlnplan.errors import HardConstraintViolation
            assert isinstance(e, HardConstraintViolation)
            continue
        full = ground(mln, evidence, simplify=False, **kw)
        assert np.array_equal(np.isnan(net.evidence), np.isnan(full.evidence))
        assert _kept(net) == _undecided_oracle(full, net.evidence)
        checked += 1
    assert checked >= 12


def test_index_lists_every_class_but_the_default():
    mln = MLN(predicates=(pred("F", "p", "p"),), domains=(("p", tuple("ABCDEFGH")),))
    layout = AtomLayout.build(mln, {"p": tuple("ABCDEFGH")})
    rng = np.random.default_rng(3)
    for fill in (0.0, 1.0, np.nan, 0.5):
        values = np.full(64, fill)
        pos = rng.choice(64, 20, replace=False)
        values[pos[:5]], values[pos[5:10]], values[pos[10:15]] = 1.0, 0.0, np.nan
        values[pos[15:]] = 0.25
        pe = EvidenceIndex(layout, values)["F"]
        assert pe.default == {0.0: FALSE, 1.0: TRUE, 0.5: DEGREE}.get(fill, UNKNOWN)
        assert sum(pe.count(c) for c in (TRUE, FALSE, UNKNOWN, DEGREE)) == 64
        assert pe.ids(pe.default) is None
        for c, expect in ((TRUE, values == 1.0), (FALSE, values == 0.0),
                          (UNKNOWN, np.isnan(values))):
            if c != pe.default:
                assert pe.ids(c).tolist() == np.flatnonzero(expect).tolist()


def test_literal_with_constant_and_repeated_variable():
    mln = MLN(predicates=(pred("R", "p", "p", "p"),), domains=(("p", ("A", "B", "C")),))
    layout = AtomLayout.build(mln, {"p": ("A", "B", "C")})
    evidence = np.zeros(27)
    true = [(0, 0, 1), (1, 1, 1), (2, 2, 1), (0, 1, 1), (2, 2, 0)]
    for t in true:
        evidence[np.ravel_multi_index(t, (3, 3, 3))] = 1.0
    index = EvidenceIndex(layout, evidence)
    a = atom("R", "x", "x", "B")  # R(x, x, B): true for x in A, B, C
    lit = joins.Literal(a, frozenset({TRUE}), layout, index, {"x": 3})
    assert lit.positive and lit.vars == ["x"] and lit.rows().tolist() == [[0], [1], [2]]
    other = joins.Literal(a, frozenset({FALSE, UNKNOWN, DEGREE}), layout, index, {"x": 3})
    assert not other.positive and other.count == 0
    b = atom("R", "x", "y", "B")
    lit = joins.Literal(b, frozenset({FALSE, UNKNOWN, DEGREE}), layout, index, {"x": 3, "y": 3})
    assert lit.count == 9 - 4
    cur = np.array([[0, 0], [0, 1], [1, 0], [2, 2]])
    assert lit.mask(["x", "y"], cur).tolist() == [False, False, True, False]
    assert Constant("B") in b.args
