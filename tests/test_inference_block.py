"""Exact inference on a single-mutex-block component (:mod:`mlnplan.inference.block_exact`)
against the general world enumeration it replaces, on random networks; and the engine's
vectorised unit weights (:func:`mlnplan.grounding.add_atom_weights`) against
:func:`mlnplan.grounding.add_ground_formulas`."""

import numpy as np
import pytest

import mlnplan.inference.exact as exact
from mlnplan.errors import GroundingError, HardConstraintViolation
from mlnplan.grounding import add_atom_weights, add_ground_formulas, ground
from mlnplan.inference import infer
from mlnplan.inference.block_exact import is_single_block
from mlnplan.inference.components import decompose
from mlnplan.inference.numeric import logsumexp, softmax
from mlnplan.logic import (MLN, And, Argument, Atom, Constant, Database, GroundAtom, Implies, Not, Or,
                           Predicate, Variable, WeightedFormula)

NAMES = tuple(f"C{k}" for k in range(7))


def _h(c):
    return Atom("h", (Constant(c),))


def _random_mln(rng, marker):
    """A block h(t<marker>) with evidence q(t), and random formulas that read one or two block
    atoms, negations, evidence atoms, some hard ones."""
    x, y = Variable("x"), Variable("y")
    formulas = [WeightedFormula(_h(c), float(rng.normal(0, 2))) for c in NAMES[:4]]
    formulas += [
        WeightedFormula(And((Atom("h", (x,)), Atom("q", (x,)))), float(rng.normal())),
        WeightedFormula(Or((Atom("h", (x,)), Atom("h", (y,)), Not(Atom("q", (y,))))), float(rng.normal())),
        WeightedFormula(Implies(Atom("q", (x,)), Not(Atom("h", (x,)))), float(rng.normal())),
        WeightedFormula(Or((_h("C1"), _h("C1"), Atom("q", (Constant("C2"),)))), float(rng.normal())),
    ]
    if rng.random() < 0.5:
        formulas.append(WeightedFormula(Not(_h(NAMES[int(rng.integers(len(NAMES)))])), None, hard=True))
    if rng.random() < 0.5:  # a hard formula false at "none", true in some worlds
        formulas.append(WeightedFormula(Or((_h("C5"), _h("C6"), _h("C0"))), None, hard=True))
    return MLN(predicates=(Predicate("h", (Argument("t", marker),)), Predicate("q", (Argument("t"),))),
               domains=(("t", NAMES),), formulas=tuple(formulas))


QUERIES = ("h", "h(C0) v h(C3)", "!h(C2) ^ q(C2)", "h(C1) v h(C4) v h(C5) v !q(C0)", "h(C6) => q(C6)")


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("marker", ["!", "?"])
def test_single_block_equals_the_enumeration(seed, marker, monkeypatch):
    rng = np.random.default_rng(seed)
    mln = _random_mln(rng, marker)
    ev = tuple((GroundAtom("q", (c,)), float(rng.random() < 0.5)) for c in NAMES)
    net = ground(mln, Database(evidence=ev), queries=("h",), closed_world=True)
    comps = decompose(net).components
    assert len(comps) == 1 and is_single_block(comps[0])
    try:
        fast = infer(net, method="exact", queries=QUERIES)
    except HardConstraintViolation:
        monkeypatch.setattr(exact, "is_single_block", lambda comp: False)
        with pytest.raises(HardConstraintViolation):
            infer(net, method="exact", queries=QUERIES)
        return
    monkeypatch.setattr(exact, "is_single_block", lambda comp: False)
    slow = infer(net, method="exact", queries=QUERIES)
    assert fast.marginals.keys() == slow.marginals.keys()
    for k in fast.marginals:
        assert fast.marginals[k] == pytest.approx(slow.marginals[k], abs=1e-12), k
    assert fast.diagnostics["log_z"] == pytest.approx(slow.diagnostics["log_z"], abs=1e-9)


def _block_net(n=5):
    mln = MLN(predicates=(Predicate("h", (Argument("t", "!"),)),), domains=(("t", NAMES[:n]),))
    return ground(mln, None, queries=("h",))


def test_add_atom_weights_is_add_ground_formulas():
    net = _block_net()
    w = np.array([0.5, -np.inf, 0.5, 2.0, 0.0])
    ids = np.array([net.atom_id(GroundAtom("h", (c,))) for c in NAMES[:5]])
    vec = add_atom_weights(net, ids, w)
    one = add_ground_formulas(net, [WeightedFormula(Not(_h(c)), None, hard=True) if v == -np.inf
                                    else WeightedFormula(_h(c), v) for c, v in zip(NAMES, w) if v != 0])
    a = infer(vec, method="exact").marginals
    b = infer(one, method="exact").marginals
    assert a == pytest.approx(b)
    assert a[GroundAtom("h", ("C1",))] == 0.0
    p = np.exp([0.5, 0.5, 2.0, 0.0])
    assert a[GroundAtom("h", ("C3",))] == pytest.approx(p[2] / p.sum())
    # one group per distinct weight, as the grounder makes of a formula with variables
    assert len(vec.groups) - len(net.groups) == 3


def test_add_atom_weights_refuses_bad_input():
    net = _block_net()
    with pytest.raises(GroundingError, match="2 atoms but 1 weights"):
        add_atom_weights(net, [0, 1], [1.0])
    with pytest.raises(GroundingError, match="out of range"):
        add_atom_weights(net, [99], [1.0])
    with pytest.raises(GroundingError, match="NaN"):
        add_atom_weights(net, [0], [np.nan])
    mln = MLN(predicates=(Predicate("h", (Argument("t"),)), Predicate("q", (Argument("t"),))),
              domains=(("t", ("A",)),))
    two = ground(mln, Database(evidence=((GroundAtom("q", ("A",)), 1.0),)), queries=("h",))
    q = two.atom_id(GroundAtom("q", ("A",)))
    with pytest.raises(HardConstraintViolation):
        add_atom_weights(two, [q], [-np.inf])
    assert add_atom_weights(two, [q], [3.0]) is two  # decided by the evidence: no factor
    with pytest.raises(GroundingError, match="one predicate"):
        add_atom_weights(two, [two.atom_id(GroundAtom("h", ("A",))), q], [1.0, 1.0])


def test_shared_softmax_is_stable():
    x = np.array([[1000.0, 1000.0 + np.log(3.0)], [-np.inf, -np.inf], [-1e4, 0.0]])
    lse = logsumexp(x, axis=1)
    assert lse[0] == pytest.approx(1000.0 + np.log(4.0))
    assert lse[1] == -np.inf
    p = softmax(x[[0, 2]], axis=1)
    assert p[0].tolist() == pytest.approx([0.25, 0.75])
    assert p[1].tolist() == [0.0, 1.0]
