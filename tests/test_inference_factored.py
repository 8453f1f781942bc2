"""Exact inference by summed tables (:mod:`mlnplan.inference.factored`) against world
enumeration, on random networks with binary atoms, exactly-one and at-most-one blocks, atoms
read twice, hard formulas, soft and fuzzy evidence."""

import numpy as np
import pytest

import mlnplan.inference.exact as exact
from mlnplan.errors import HardConstraintViolation
from mlnplan.grounding import ground
from mlnplan.inference import infer
from mlnplan.logic import (MLN, And, Argument, Atom, Constant, Database, GroundAtom, Iff, Implies,
                           Not, Or, Predicate, Variable, WeightedFormula)

T = ("A", "B", "C")
U = ("K", "L", "M", "N")
x, y, z = Variable("x"), Variable("y"), Variable("z")
POOL = (Atom("p", (x,)), Atom("p", (y,)), Atom("h", (x, z)), Atom("h", (y, z)), Atom("g", (z,)),
        Atom("q", (x,)), Atom("p", (Constant("A"),)), Atom("h", (Constant("B"), Constant("L"))),
        Atom("g", (Constant("K"),)))


def _formula(rng, depth=0):
    if depth >= 2 or rng.random() < 0.35:
        a = POOL[int(rng.integers(len(POOL)))]
        return Not(a) if rng.random() < 0.3 else a
    kind = int(rng.integers(4))
    n = int(rng.integers(2, 4))
    parts = tuple(_formula(rng, depth + 1) for _ in range(n))
    if kind == 0:
        return And(parts)
    if kind == 1:
        return Or(parts)
    if kind == 2:
        return Implies(parts[0], parts[1])
    return Iff(parts[0], parts[1])


def _random_net(rng, marker):
    formulas = [WeightedFormula(_formula(rng), float(rng.normal(0, 1.5)))
                for _ in range(int(rng.integers(2, 6)))]
    if rng.random() < 0.5:
        formulas.append(WeightedFormula(_formula(rng), None, hard=True))
    mln = MLN(predicates=(Predicate("p", (Argument("t"),)),
                          Predicate("h", (Argument("t"), Argument("u", marker))),
                          Predicate("g", (Argument("u", "?"),)),
                          Predicate("q", (Argument("t"),))),
              domains=(("t", T), ("u", U)), formulas=tuple(formulas))
    ev = [(GroundAtom("q", (c,)), float(rng.choice([0.0, 1.0, 0.3]))) for c in T]
    if rng.random() < 0.5:  # soft evidence on a free atom
        ev.append((GroundAtom("p", ("B",)), float(rng.uniform(0.1, 0.9))))
    if rng.random() < 0.5:  # one block fixed by evidence
        ev.append((GroundAtom("h", ("C", "M")), 1.0))
    return mln, Database(evidence=tuple(ev))


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("marker", ["!", "?"])
def test_factored_equals_the_enumeration(seed, marker, monkeypatch):
    rng = np.random.default_rng(seed)
    mln, db = _random_net(rng, marker)
    try:
        net = ground(mln, db, queries=("p", "h", "g"))
    except HardConstraintViolation:  # the evidence violates a random hard formula
        return
    used = []
    real = exact.factored_marginals

    def counted(*args, **kw):
        got = real(*args, **{**kw, "cost": None})  # always, cheaper or not
        used.append(got is not None)
        return got

    monkeypatch.setattr(exact, "factored_marginals", counted)
    try:
        fast = infer(net, method="exact")
    except HardConstraintViolation:
        monkeypatch.setattr(exact, "factored_marginals", lambda *a, **k: None)
        with pytest.raises(HardConstraintViolation):
            infer(net, method="exact")
        return
    monkeypatch.setattr(exact, "factored_marginals", lambda *a, **k: None)
    slow = infer(net, method="exact")
    assert fast.marginals.keys() == slow.marginals.keys()
    for k in fast.marginals:
        assert fast.marginals[k] == pytest.approx(slow.marginals[k], abs=1e-10), k
    assert fast.diagnostics["log_z"] == pytest.approx(slow.diagnostics["log_z"], abs=1e-8)
    if used:
        assert all(used)


def test_the_random_networks_exercise_the_factored_path(monkeypatch):
    """The comparison above is not vacuous: most of its networks have a component it solves."""
    calls = []
    real = exact.factored_marginals

    def counted(*args, **kw):
        got = real(*args, **{**kw, "cost": None})
        calls.append(got is not None)
        return got

    monkeypatch.setattr(exact, "factored_marginals", counted)
    solved = 0
    for seed in range(20):
        mln, db = _random_net(np.random.default_rng(seed), "!")
        calls.clear()
        try:
            infer(ground(mln, db, queries=("p", "h", "g")), method="exact")
        except HardConstraintViolation:
            continue
        solved += any(calls)
    assert solved >= 10


def test_formula_queries_fall_back_to_the_enumeration(monkeypatch):
    """A ground-formula query needs the worlds themselves: the summed tables decline it (and
    the answer is the enumeration's)."""
    from mlnplan.inference.components import decompose
    from mlnplan.inference.targets import resolve_targets

    rng = np.random.default_rng(1)
    mln, db = _random_net(rng, "!")
    net = ground(mln, db, queries=("p", "h", "g"))
    targets = resolve_targets(net, ("p(A) v g(K)", "p"))
    comp = decompose(net, linked=[t.ids for t in targets if t.ids is not None]).components[0]
    assert exact.factored_marginals(net, comp, targets) is None
    mine = set(comp.binary.tolist()) | {int(a) for ids, _ in comp.blocks for a in ids}
    atoms = [t for t in targets if t.atom_id is not None and t.atom_id in mine]
    assert atoms and exact.factored_marginals(net, comp, atoms) is not None  # atoms: taken
    both = infer(net, method="exact", queries=("p(A) v g(K)", "p"))
    monkeypatch.setattr(exact, "factored_marginals", lambda *a, **k: None)
    slow = infer(net, method="exact", queries=("p(A) v g(K)", "p"))
    assert both.marginals == pytest.approx(slow.marginals, abs=1e-12)
