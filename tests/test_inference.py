"""Exact and MAP inference on models built from the logic dataclasses."""

import math
import time
from pathlib import Path

import numpy as np
import pytest

from mlnplan.errors import HardConstraintViolation, TooManyWorldsError, UnknownMethodError
from mlnplan.grounding import ground
from mlnplan.inference import MAP_METHODS, MARGINAL_METHODS, METHODS, count_worlds, infer, query
from mlnplan.logic import Atom, Constant
from test_inference_models import (
    MLN, And, GroundAtom, Implies, Not, Or, Variable, atom, db, hard, options_for, pred, smokers,
    smokers_db, soft,
)



def _hs(formula):
    return MLN(predicates=(pred("h", "t"), pred("s", "t")), domains=(("t", ("A",)),),
               formulas=(hard(formula),))


def test_hard_disjunction_textbook():
    r = query(_hs(Or((atom("h", "x"), atom("s", "x")))), None, queries=("h", "s"))
    assert r[GroundAtom("h", ("A",))] == pytest.approx(2 / 3, abs=1e-12)


def test_hard_implication_textbook():
    r = query(_hs(Implies(atom("h", "x"), atom("s", "x"))), None, queries=("h", "s"))
    assert r[GroundAtom("h", ("A",))] == pytest.approx(1 / 3, abs=1e-12)
    assert r[GroundAtom("s", ("A",))] == pytest.approx(2 / 3, abs=1e-12)


def test_smokers_exact_from_dataclasses():
    r = query(smokers(), smokers_db(), queries=("Smokes", "Cancer", "Friends"))
    assert r["Smokes(Ann)"] == pytest.approx(0.436830, abs=1e-4)
    assert r["Smokes(Bob)"] == pytest.approx(0.244758, abs=1e-4)
    assert r["Friends(Bob,Ann)"] == pytest.approx(0.376254, abs=1e-4)
    assert r["Cancer(Ann)"] == 1.0 and r["Friends(Bob,Bob)"] == pytest.approx(0.5)
    assert r.n_ground_atoms == 8 and r.n_ground_factors == 4 and r.seconds >= 0
    assert r.diagnostics["worlds"] == 32


def test_query_on_ground_formula_and_pattern():
    from mlnplan.grounding.queries import Query

    f = And((Atom("Smokes", (Constant("Ann"),)), Atom("Smokes", (Constant("Bob"),))))
    net = ground(smokers(), smokers_db(), queries=("Smokes", "Friends"))
    r = infer(net, queries=[Query("formula", "both", formula=f), "Friends(x,Ann)"])
    # check the formula's probability against a brute-force sum over the exact world weights
    atoms = [net.atom_id(GroundAtom("Smokes", (p,))) for p in ("Ann", "Bob")]
    joint = _brute_force(net, lambda w: w[atoms[0]] * w[atoms[1]])
    assert r["both"] == pytest.approx(joint, abs=1e-10)
    assert set(map(str, r.marginals)) == {"both", "Friends(Ann,Ann)", "Friends(Bob,Ann)"}


def _brute_force(net, fn):
    """Sum over every assignment of the unknown atoms, one world at a time (the slow oracle)."""
    unknown = net.unknown_atoms()
    num = z = 0.0
    for bits in range(2 ** len(unknown)):
        w = np.nan_to_num(net.evidence, nan=0.0)
        w[unknown] = [(bits >> k) & 1 for k in range(len(unknown))]
        ok = all((g.truth(w) >= 1).all() for g in net.groups if g.hard)
        ok &= all(w[b].sum() == 1 if ex else w[b].sum() <= 1 for b, ex in zip(net.blocks, net.exhaustive))
        if not ok:
            continue
        p = math.exp(net.log_weight(w))
        z += p
        num += p * fn(w)
    return num / z


def test_twenty_free_atoms_exactly():
    consts = tuple(f"C{i}" for i in range(20))
    mln = MLN(predicates=(pred("P", "t"), pred("Q", "t")), domains=(("t", consts),),
              formulas=(soft(atom("P", "x"), 0.7),))
    r = query(mln, None, queries=("P", "Q(C3)"))
    # independent atoms: 20 components of 2 worlds each; the 20 Q atoms are not even enumerated
    assert r.diagnostics["components"] == 20 and r.diagnostics["worlds"] == 40
    expect = 1 / (1 + math.exp(-0.7))
    assert all(r[GroundAtom("P", (c,))] == pytest.approx(expect, abs=1e-9) for c in consts)
    assert len(r.marginals) == 21 and r["Q(C3)"] == 0.5


def test_twenty_coupled_atoms_match_transfer_matrix():
    # a chain P(Ci) ^ P(Ci+1) with weight 0.5: the marginal of the first atom has a closed form
    n = 20
    consts = tuple(f"C{i}" for i in range(n))
    mln = MLN(predicates=(pred("P", "t"), pred("Next", "t", "t")), domains=(("t", consts),),
              formulas=(soft(And((atom("Next", "x", "y"), atom("P", "x"), atom("P", "y"))), 0.5),
                        soft(atom("P", "x"), -0.3)))
    evidence = db(*[("Next", (consts[i], consts[i + 1]), 1.0) for i in range(n - 1)])
    r = query(mln, evidence, queries=("P",))
    assert r.diagnostics["worlds"] == 2 ** 20
    # transfer matrices
    node = np.array([1.0, math.exp(-0.3)])
    edge = np.array([[1.0, 1.0], [1.0, math.exp(0.5)]])
    fwd = [node]
    for _ in range(n - 1):
        fwd.append((fwd[-1] @ edge) * node)
    bwd = [np.ones(2)]
    for _ in range(n - 1):
        bwd.append(edge @ (node * bwd[-1]))
    bwd = bwd[::-1]
    for i in (0, 7, 19):
        m = fwd[i] * bwd[i]
        assert r[GroundAtom("P", (consts[i],))] == pytest.approx(m[1] / m.sum(), abs=1e-9)


def test_too_many_worlds_is_fast_and_clear():
    consts = tuple(f"C{i}" for i in range(60))
    mln = MLN(predicates=(pred("P", "t"), pred("Next", "t", "t")), domains=(("t", consts),),
              formulas=(soft(And((atom("Next", "x", "y"), atom("P", "x"), atom("P", "y"))), 1.0),))
    chain = db(*[("Next", (consts[i], consts[i + 1]), 1.0) for i in range(59)])
    net = ground(mln, chain, queries=("P",))
    t0 = time.process_time()
    with pytest.raises(TooManyWorldsError, match="limit"):
        infer(net, method="exact")
    assert time.process_time() - t0 < 1.0
    with pytest.raises(TooManyWorldsError):
        infer(ground(smokers(), smokers_db(), queries=("Smokes", "Friends")), max_worlds=16)


def test_unknown_method_lists_known():
    with pytest.raises(UnknownMethodError, match="exact") as e:
        infer(ground(smokers(), smokers_db()), method="gibbs-ish")
    for m in METHODS:
        assert m in str(e.value)


def test_contradictory_evidence_through_blocks_raises():
    # h(A) v s(A) hard, and both false by closed world: no world left
    mln = _hs(Or((atom("h", "x"), atom("s", "x"))))
    with pytest.raises(HardConstraintViolation):
        query(mln, db(("h", ("A",), 0.0), ("s", ("A",), 0.0)), queries=())


@pytest.mark.parametrize("method", list(METHODS))
def test_hard_formulas_unsatisfiable_together(method):
    mln = MLN(predicates=(pred("h", "t"),), domains=(("t", ("A",)),),
              formulas=(hard(atom("h", "x")), hard(Not(atom("h", "x")))))
    with pytest.raises(HardConstraintViolation):
        query(mln, None, queries=("h",), method=method,
                  **options_for(method, seed=0, max_flips=50, samples=50))


def test_blocks_enumerate_exactly_one_value():
    mln = MLN(predicates=(pred("Col", "obj", "colour!"),),
              domains=(("obj", ("O",)), ("colour", ("R", "G", "B"))),
              formulas=(soft(atom("Col", "x", "R"), 1.0), soft(atom("Col", "x", "G"), 2.0)))
    r = query(mln, None, queries=("Col",))
    z = math.e + math.e ** 2 + 1
    assert r["Col(O,R)"] == pytest.approx(math.e / z)
    assert r["Col(O,G)"] == pytest.approx(math.e ** 2 / z)
    assert r.diagnostics["worlds"] == 3
    amo = MLN(predicates=(pred("Col", "obj", "colour?"),), domains=mln.domains,
              formulas=mln.formulas)
    r2 = query(amo, None, queries=("Col",))
    assert r2["Col(O,B)"] == pytest.approx(1 / (z + 1))
    assert count_worlds(ground(amo, None, queries=("Col",))) == 4


def test_soft_evidence_prior():
    mln = MLN(predicates=(pred("P", "t"), pred("Q", "t")), domains=(("t", ("A",)),),
              formulas=(soft(Implies(atom("P", "x"), atom("Q", "x")), 1.0),))
    r = query(mln, db(("P", ("A",), 0.7)), queries=("P", "Q"), closed_world=False)
    # weights: (P,Q) = 00: .3e, 01: .3e, 10: .7, 11: .7e
    z = 0.3 * math.e * 2 + 0.7 + 0.7 * math.e
    assert r["P(A)"] == pytest.approx((0.7 + 0.7 * math.e) / z)
    assert r["Q(A)"] == pytest.approx((0.3 * math.e + 0.7 * math.e) / z)


def test_fuzzy_degree_scales_the_weight():
    mln = MLN(predicates=(pred("Q", "t"), pred("F", "t", fuzzy=True)), domains=(("t", ("A",)),),
              formulas=(soft(And((atom("Q", "x"), atom("F", "x"))), 2.0),))
    r = query(mln, db(("F", ("A",), 0.4)), queries=("Q", "F"), logic="fuzzy")
    assert r["Q(A)"] == pytest.approx(1 / (1 + math.exp(-0.8)))
    assert r["F(A)"] == pytest.approx(0.4)


def _random_model(seed):
    rng = np.random.default_rng(seed)
    consts = ("A", "B", "C")
    forms = (
        soft(Implies(atom("S", "x"), atom("C", "x")), float(rng.normal(0, 2))),
        soft(Implies(atom("F", "x", "y"), And((atom("S", "x"), atom("S", "y")))), float(rng.normal(0, 2))),
        soft(Or((atom("C", "x"), atom("S", "x"))), float(rng.normal(0, 2))),
        soft(atom("F", "x", "y"), float(rng.normal(0, 1))),
    )
    mln = MLN(predicates=(pred("S", "p"), pred("C", "p"), pred("F", "p", "p")),
              domains=(("p", consts),), formulas=forms)
    evidence = db(("F", ("A", "A"), 1.0), ("F", ("B", "B"), 0.0), ("F", ("C", "C"), 1.0),
                  ("C", ("A",), 0.0))
    return mln, evidence


@pytest.mark.parametrize("method", MAP_METHODS)
@pytest.mark.parametrize("seed", range(4))
def test_map_methods_find_the_exact_map(method, seed):
    mln, evidence = _random_model(seed)
    net = ground(mln, evidence, queries=("S", "C", "F"))
    best = infer(net, method="exact-map")
    got = infer(net, method=method, **options_for(method, seed=seed))
    assert got.map is not None
    assert net.log_weight(got.world) == pytest.approx(net.log_weight(best.world), abs=1e-9)
    assert set(got.map.values()) <= {0.0, 1.0}


@pytest.mark.parametrize("method", MAP_METHODS)
def test_map_respects_hard_formulas_and_blocks(method):
    mln = MLN(predicates=(pred("Col", "obj", "colour!"), pred("Warm", "obj")),
              domains=(("obj", ("O1", "O2")), ("colour", ("R", "G", "B"))),
              formulas=(hard(Implies(atom("Col", "x", "R"), atom("Warm", "x"))),
                        soft(atom("Col", "x", "R"), 3.0), soft(atom("Warm", "x"), -1.0)))
    r = infer(ground(mln, None, queries=("Col", "Warm")), method=method,
              **options_for(method, seed=0))
    assert r["Col(O1,R)"] == 1 and r["Warm(O1)"] == 1
    assert r["Col(O1,G)"] == 0 and r["Col(O1,B)"] == 0


def test_maxwalksat_is_seedable():
    mln, evidence = _random_model(7)
    net = ground(mln, evidence, queries=("S", "C", "F"))
    a = infer(net, method="map", seed=5, restarts=1, max_flips=20)
    b = infer(net, method="map", seed=5, restarts=1, max_flips=20)
    assert np.array_equal(a.world, b.world)


def test_exact_result_as_json_dict():
    r = query(smokers(), smokers_db(), queries=("Friends(Bob,Ann)",))
    assert list(r.as_dict()["marginals"]) == ["Friends(Bob,Ann)"]
    m = query(smokers(), smokers_db(), queries=("Smokes",), method="map", seed=0)
    assert set(m.as_dict()["map"].values()) <= {0, 1}


def test_every_method_is_classified():
    assert set(MAP_METHODS) | set(MARGINAL_METHODS) == set(METHODS)


@pytest.mark.parametrize("method", [m for m in MARGINAL_METHODS if m != "exact"])
def test_samplers_agree_with_exact(method):
    net = ground(smokers(), smokers_db(), queries=("Smokes", "Friends"))
    oracle = infer(net, method="exact")
    got = infer(net, method=method, seed=3)
    for k, p in oracle.marginals.items():
        assert got.marginals[k] == pytest.approx(p, abs=0.06), k


@pytest.mark.parametrize("method", MARGINAL_METHODS)
def test_marginal_methods_respect_hard_formulas(method):
    r = query(_hs(Implies(atom("h", "x"), atom("s", "x"))), None, queries=("h", "s"),
              method=method, **options_for(method, seed=0))
    assert r[GroundAtom("h", ("A",))] == pytest.approx(1 / 3, abs=0.05)
    assert r[GroundAtom("s", ("A",))] == pytest.approx(2 / 3, abs=0.05)


def test_twenty_densely_coupled_atoms_exactly():
    # every pair of the 20 atoms shares a factor: one component of 2**20 worlds; by symmetry the
    # marginal follows from the distribution of the number k of true atoms
    n, a, b = 20, 0.4, -0.05
    consts = tuple(f"C{i}" for i in range(n))
    from mlnplan.logic import Equals

    mln = MLN(predicates=(pred("P", "t"),), domains=(("t", consts),),
              formulas=(soft(atom("P", "x"), a),
                        soft(And((atom("P", "x"), atom("P", "y"), Not(Equals(Variable("x"), Variable("y"))))), b)))
    r = query(mln, None, queries=("P",))
    assert r.diagnostics["components"] == 1 and r.diagnostics["worlds"] == 2 ** n
    ks = np.arange(n + 1)
    logw = np.array([math.lgamma(n + 1) - math.lgamma(k + 1) - math.lgamma(n - k + 1)
                     + a * k + b * k * (k - 1) for k in ks])
    w = np.exp(logw - logw.max())
    expect = float((w * ks).sum() / w.sum() / n)
    assert all(v == pytest.approx(expect, abs=1e-9) for v in r.marginals.values())


def test_components_and_a_formula_query_across_them():
    from mlnplan.grounding.queries import Query
    from mlnplan.inference.components import decompose

    mln = MLN(predicates=(pred("P", "t"),), domains=(("t", ("A", "B", "C")),),
              formulas=(soft(atom("P", "x"), 0.8),))
    net = ground(mln, None, queries=("P",))
    assert [c.n_worlds for c in decompose(net).components] == [2, 2, 2]
    f = And((Atom("P", (Constant("A"),)), Atom("P", (Constant("B"),))))
    linked = decompose(net, linked=[np.array([0, 1])])
    assert sorted(c.n_worlds for c in linked.components) == [2, 4]
    r = infer(net, queries=[Query("formula", "both", formula=f), "P(C)"])
    s = 1 / (1 + math.exp(-0.8))
    assert r["both"] == pytest.approx(s * s, abs=1e-12)
    assert r["P(C)"] == pytest.approx(s, abs=1e-12)
    m = infer(net, method="exact-map")
    assert m.diagnostics["components"] == 3 and set(m.map.values()) == {1.0}


BAD_VALUES = {"seed": [-1, 1.5, True], "max_worlds": [0, 2.5], "max_flips": [-3, 0],
              "restarts": [0, -1], "noise": [-0.1, 1.5, float("nan")], "samples": [0, "10"],
              "burn_in": [-1], "chains": [0], "thin": [0], "time_limit": [-1.0, float("inf")],
              "progress": ["yes", 1]}


@pytest.mark.parametrize("method", list(METHODS))
def test_out_of_range_options_are_invalid_option_errors(method):
    # a negative seed reached numpy as a ValueError traceback; max_flips / restarts <= 0 were
    # silently accepted (0 flips, or one restart)
    from mlnplan.errors import InvalidOptionError

    spec = METHODS[method]
    net = ground(smokers(), smokers_db(), queries=("Smokes",))
    for name in spec.option_names:
        for bad in BAD_VALUES[name]:
            with pytest.raises(InvalidOptionError, match=f"{method}.*{name}"):
                query(smokers(), smokers_db(), queries=("Smokes",), method=method, **{name: bad})
            with pytest.raises(InvalidOptionError, match=name):
                infer(net, method=method, **{name: bad})


@pytest.mark.parametrize("method", list(METHODS))
def test_options_a_method_does_not_take_are_refused_with_its_options(method):
    # every method shared one signature and silently ignored the options it did not use
    from mlnplan.errors import InvalidOptionError

    spec = METHODS[method]
    net = ground(smokers(), smokers_db(), queries=("Smokes",))
    foreign = [n for n in BAD_VALUES if not spec.takes(n)] + ["bogus"]
    for name in foreign:
        with pytest.raises(InvalidOptionError) as e:
            infer(net, method=method, **{name: 1})
        assert repr(name) in str(e.value) and repr(method) in str(e.value)
        for own in spec.option_names:
            assert own in str(e.value)
        with pytest.raises(InvalidOptionError):
            query(smokers(), smokers_db(), queries=("Smokes",), method=method, **{name: 1})
    assert infer(net, method="map", seed=0, max_flips=1, restarts=1).map is not None


def test_infer_refuses_what_is_not_a_ground_network():
    with pytest.raises(TypeError, match="GroundNetwork"):
        infer(smokers())


def test_map_reports_atoms_no_factor_reads_at_their_likelier_value():
    # QA G4: Smokes(Ann) is in no factor once Cancer(Ann) is true and Friends is closed, so any
    # value is a MAP; MaxWalkSAT left it at a random value (the docs example flipped between runs)
    from mlnplan.api import load_db, load_mln, parse_db
    from mlnplan.inference import query

    root = Path(__file__).resolve().parent.parent / "examples" / "smokers"
    mln = load_mln(root / "smokers.mln")
    [ev] = load_db(root / "evidence.db", mln)
    exact = query(mln, ev, queries=("Smokes", "Cancer"), method="exact-map").map
    for _ in range(10):
        assert query(mln, ev, queries=("Smokes", "Cancer"), method="map").map == exact
    # soft evidence on an atom no factor reads: its likelier value
    [soft_ev] = parse_db("0.8 Smokes(Ann)\n0.3 Smokes(Bob)\nCancer(Ann)\n!Cancer(Bob)\n"
                         "!Friends(Ann,Bob)\n", mln)
    got = query(mln, soft_ev, queries=("Smokes",), method="map", closed=("Friends",))
    assert got.as_dict() == {"map": {"Smokes(Ann)": 1, "Smokes(Bob)": 0}}


def test_query_arguments_of_the_wrong_shape_are_errors_not_tracebacks():
    from mlnplan.errors import InvalidOptionError
    from mlnplan.grounding.queries import parse_query
    from mlnplan.inference import query

    mln, ev = smokers(), smokers_db()
    with pytest.raises(InvalidOptionError, match="queries must be"):
        query(mln, ev, queries=123)
    with pytest.raises(InvalidOptionError, match="closed_world must be"):
        query(mln, ev, queries=("Smokes",), closed_world="yes")
    # a single name is one predicate, not its letters
    one = query(mln, ev, queries="Cancer", open_world="Smokes").as_dict()
    listed = query(mln, ev, queries=["Cancer"], open_world=["Smokes"]).as_dict()
    assert one == listed and set(one["marginals"]) == {"Cancer(Ann)", "Cancer(Bob)"}
    assert query(mln, ev, queries=None).as_dict() == query(mln, ev).as_dict()
    net = ground(mln, ev)
    single = infer(net, queries=parse_query("Smokes(Bob)", mln)).as_dict()
    assert list(single["marginals"]) == ["Smokes(Bob)"]
    with pytest.raises(InvalidOptionError, match="queries must be"):
        infer(net, queries=7)


def test_many_single_atom_components_are_fast_and_exact():
    # 20000 components of one atom each took 18 s (a scan of all targets per component)
    from mlnplan.api import parse_db, parse_mln
    from mlnplan.inference import query

    mln = parse_mln("person = {1,...,20000}\nSmokes(person)\n1 Smokes(x)\n")
    t0 = time.process_time()
    r = query(mln, None, queries=("Smokes",))
    assert time.process_time() - t0 < 8.0
    assert r["Smokes(17)"] == pytest.approx(1 / (1 + math.exp(-1.0)), abs=1e-12)
    assert r.diagnostics["log_z"] == pytest.approx(20000 * math.log1p(math.e), rel=1e-12)
    # soft evidence, a hard formula and a two-atom component next to single-atom ones
    mln = parse_mln("t = {A, B, C, D}\nS(t)\nC(t)\nL(t, t)\n1.5 S(x)\nS(x) v C(x).\n"
                    "2 L(x, y) => (S(x) <=> S(y))\n")
    [ev] = parse_db("0.8 S(A)\nC(A)\n!C(B)\nC(C)\nC(D)\nL(C,D)\n", mln)
    r = query(mln, ev, queries=("S",), closed=("C", "L"), closed_world=False)
    e = math.exp(1.5)
    assert r["S(A)"] == pytest.approx(0.8 * e / (0.8 * e + 0.2), abs=1e-12)
    assert r["S(B)"] == pytest.approx(1.0)  # the hard formula with C(B) false
    # S(C), S(D) share L(C,D): worlds 00, 01, 10, 11 with weights 1*e^2, e, e, e^2*e^2
    w = [math.exp(2), e, e, math.exp(3 + 2)]
    assert r["S(C)"] == pytest.approx((w[2] + w[3]) / sum(w), abs=1e-12)
    with pytest.raises(HardConstraintViolation):
        [bad] = parse_db("!C(B)\n!S(B)\n", mln)
        query(mln, bad, queries=("S",), closed_world=False)


def test_default_flips_are_capped_and_zero_cost_is_zero():
    from mlnplan.api import parse_mln
    from mlnplan.inference.maxwalksat import MAX_DEFAULT_FLIPS, default_max_flips

    assert default_max_flips(3) == 200 and default_max_flips(1000) == 20000
    assert default_max_flips(10 ** 6) == MAX_DEFAULT_FLIPS == 100_000  # was 20 million
    mln = parse_mln("person = {1,...,40}\nS(person)\nF(person,person)\n"
                    "1.5 F(x,y) => (S(x) <=> S(y))\n")
    r = infer(ground(mln, None, queries=("S",)), method="map", seed=3)
    assert r.diagnostics["cost"] == 0.0  # a satisfiable network: exactly 0, not -7.8e-13


SAMPLERS = [m for m in MARGINAL_METHODS if m != "exact"]


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_give_two_thirds_for_the_hard_disjunction(method):
    # MC-SAT's SampleSAT gave 0.63 for h(x) v s(x). alone (not near-uniform)
    mln = _hs(Or((atom("h", "x"), atom("s", "x"))))
    for seed in range(3):
        r = query(mln, None, queries=("h", "s"), method=method, seed=seed)
        assert r["h(A)"] == pytest.approx(2 / 3, abs=0.01) and r["s(A)"] == pytest.approx(2 / 3, abs=0.01)


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_on_the_issue_mixing_cases(method):
    from mlnplan.api import parse_db, parse_mln

    # (a) a mutex block under a formula that gives every world the same weight: all 0.5;
    # MC-SAT gave Pa(Gn,Ann) = 1.0, 0.167, 0.977, 0.906 over seeds 0-3
    mln = parse_mln("thing = {Gn, Rd}\nperson = {Bob, Ann}\nPa(thing, person!)\n"
                    "Rc(person, thing)\n-1.4294 Pa(z, y) <=> Rc(x, u)\n")
    [ev] = parse_db("!Rc(Bob,Gn)\n!Rc(Ann,Rd)\n", mln)
    exact = query(mln, ev, queries=("Pa", "Rc"))
    assert {p for k, p in exact.marginals.items() if k.predicate == "Pa"} == {0.5}
    for seed in range(4):
        r = query(mln, ev, queries=("Pa", "Rc"), method=method, seed=seed)
        assert max(abs(r.marginals[k] - p) for k, p in exact.marginals.items()) < 0.02, seed
    # (b) two strong opposite weights: 0.5; MC-SAT stayed at its start (0 or 1)
    mln = parse_mln("t = {A}\nP(t)\n10 P(x)\n10 !P(x)\n")
    for seed in range(4):
        assert query(mln, None, queries=("P",), method=method, seed=seed)["P(A)"] == \
            pytest.approx(0.5, abs=0.02)


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_soft_evidence_and_formula_queries(method):
    from mlnplan.api import parse_db, parse_mln

    mln = parse_mln("t = {A, B}\nP(t)\nQ(t)\n1 P(x) => Q(x)\n0.5 Q(x) ^ Q(y)\n")
    [ev] = parse_db("0.8 P(A)\nQ(B)\n", mln)
    queries = ("P", "Q", "P(A) ^ !Q(A)", "P(A) v P(B)")
    exact = query(mln, ev, queries=queries, closed_world=False)
    got = query(mln, ev, queries=queries, closed_world=False, method=method, seed=2)
    assert got.marginals.keys() == exact.marginals.keys()
    for k, p in exact.marginals.items():
        assert got.marginals[k] == pytest.approx(p, abs=0.03), k
    assert got["Q(B)"] == 1.0  # evidence is clamped
    assert abs(exact["P(A)"] - 0.8) > 0.015  # the model moves it away from the prior's 0.8


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_flag_a_run_that_did_not_mix(method, caplog):
    # an attractive coupling that no move here can cross: P(x) ^ P(y) and !P(x) ^ !P(y), weight
    # 3 each, over 6 constants, with a field on P(A); every chain freezes in all-true or
    # all-false (exact: P(A) about 0.62), cluster moves cannot help (flipping a cluster makes its
    # selected rows false) and the field breaks the flip symmetry the component flip needs
    import logging

    from mlnplan.api import parse_mln

    caplog.set_level(logging.INFO, logger="mlnplan.inference.sampling")
    mln = parse_mln("t = {A, B, C, D, E, F}\nP(t)\n3 P(x) ^ P(y)\n3 !P(x) ^ !P(y)\n0.5 P(A)\n")
    r = query(mln, None, queries=("P",), method=method, seed=0)
    assert r.diagnostics["mixed"] is False and r.diagnostics["max_spread"] > 0.5
    assert "component_flips" not in r.diagnostics
    assert "did not mix" in caplog.text
    ok = query(smokers(), smokers_db(), queries=("Smokes", "Friends"), method=method, seed=0)
    assert ok.diagnostics["mixed"] is True and ok.diagnostics["max_rhat"] < 1.1
    assert ok.diagnostics["chains"] == 16 and ok.diagnostics["samples"] == 250


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_mix_a_flip_symmetric_coupling_by_component_flips(method):
    # the same coupling without the field: the model is unchanged when every P atom is negated
    # (each formula becomes the other), so a Metropolis flip of the whole component is always
    # accepted; before it, both samplers froze (mixed: False, spread 1, answers 0 or 1 per
    # chain). Oracle: exact inference, for the atoms and for a formula query (P(A) ^ P(B) is
    # about 1/2, not the 1/4 of independent atoms)
    from mlnplan.api import parse_mln

    mln = parse_mln("t = {A, B, C, D, E, F}\nP(t)\n3 P(x) ^ P(y)\n3 !P(x) ^ !P(y)\n")
    queries = ("P", "P(A) ^ P(B)")
    exact = query(mln, None, queries=queries)
    assert exact["P(A) ^ P(B)"] > 0.45
    for seed in (0, 1):
        r = query(mln, None, queries=queries, method=method, seed=seed)
        assert r.diagnostics["mixed"] is True and r.diagnostics["component_flips"] > 1
        assert max(abs(r.marginals[k] - p) for k, p in exact.marginals.items()) < 0.03, seed
    # a model without the symmetry does not get the move (its random stream is unchanged)
    plain = query(smokers(), smokers_db(), queries=("Smokes",), method=method, seed=0)
    assert "component_flips" not in plain.diagnostics


def test_split_rhat_of_chains_that_agree_on_a_tiny_probability_is_one():
    # benchmarks/samplers.py, MC-SAT on smokers with 100 people: P(Smokes(P56)) about 5e-7, its
    # Rao-Blackwellised values varied by less than 1e-6 within every chain and the chains'
    # means differed by up to ~5e-7; the absolute variance test called that "different constant
    # values" (split-R-hat inf, mixed False) for a spread no answer can show
    from mlnplan.inference.sampling import split_rhat

    n = np.array([125, 125])
    rng = np.random.default_rng(0)
    means = 5e-7 + 6e-7 * rng.random((16, 2, 1))                   # per chain and half
    values = means[..., None] + 1e-8 * rng.standard_normal((16, 2, 1, 125))
    sums, squares = values.sum(axis=-1), (values ** 2).sum(axis=-1)
    assert split_rhat(sums, squares, n) == pytest.approx([1.0])
    # chains at constant values that differ visibly are still infinite (did not mix)
    stuck = np.repeat(np.array([0.2, 0.2, 0.3, 0.3])[:, None, None], 2, axis=1) * 125
    assert split_rhat(stuck, stuck ** 2 / 125, n).tolist() == [np.inf]
    # and a chain that moves is judged by the formula, as before
    assert split_rhat(sums * 1e5, squares * 1e10, n)[0] > 1.1


@pytest.mark.parametrize("method", SAMPLERS)
def test_samplers_mix_a_strong_ferromagnet_by_cluster_moves(method):
    # 3 P(x) <=> P(y) over 6 constants: all-true and all-false outweigh every other world by
    # exp(30), so single-atom moves froze each chain at its start (mixed: False, answers 0 or
    # 1); a Swendsen-Wang cluster move through MC-SAT's slice flips the whole cluster. Oracle:
    # exact inference; with a field, the answer is not 1/2 by symmetry
    from mlnplan.api import parse_mln

    for field, seed in (("", 0), ("1 P(A)\n", 1)):
        mln = parse_mln("t = {A, B, C, D, E, F}\nP(t)\n3 P(x) <=> P(y)\n" + field)
        exact = query(mln, None, queries=("P",))
        r = query(mln, None, queries=("P",), method=method, seed=seed)
        assert r.diagnostics["mixed"] is True and r.diagnostics["cluster_flips"] > 1
        assert max(abs(r.marginals[k] - p) for k, p in exact.marginals.items()) < 0.02
    assert abs(exact["P(B)"] - 0.5) > 0.1


def test_gibbs_with_hard_formulas_stays_feasible_and_moves():
    # pracmln's noisy-or: alarm(x) <=> cause1 v cause2 (hard) freezes single-atom moves; the
    # free atoms of each hard grounding move jointly, and every world kept satisfies it
    from mlnplan.inference.chains import Chains

    mln = MLN(predicates=(pred("h", "t"), pred("s", "t"), pred("a", "t")), domains=(("t", ("A", "B")),),
              formulas=(hard(Implies(atom("a", "x"), Or((atom("h", "x"), atom("s", "x"))))),
                        hard(Implies(Or((atom("h", "x"), atom("s", "x"))), atom("a", "x"))),
                        soft(atom("h", "x"), 0.7), soft(atom("s", "x"), -0.4)))
    net = ground(mln, None, queries=("h", "s", "a"))
    c = Chains(net, chains=3, rng=0)
    seen = set()
    for _ in range(200):
        c.gibbs_sweep()
        for g in net.groups:
            assert not g.hard or (g.truth(c.x.astype(float)) == 1).all()
        seen.update(map(tuple, c.x.tolist()))
    assert len(seen) > 8  # it moves between the feasible worlds
    exact = infer(net)
    got = infer(net, method="gibbs", seed=0)
    assert max(abs(got.marginals[k] - p) for k, p in exact.marginals.items()) < 0.02


@pytest.mark.parametrize("method", list(METHODS))
def test_weights_whose_sum_overflows_are_refused_with_the_formula(method):
    # 1e308 P(x) twice printed NaN (exit 0); 1.7e308 P(x) v P(y) gave a non-optimal exact MAP
    from mlnplan.api import parse_mln
    from mlnplan.errors import GroundingError

    # named by line and text (MLN.formula_label), as the grounder's messages name formulas
    for text, formula in (("1e308 P(x)\n1e308 P(x)\n", r"P\(x\)"),
                          ("1.7e308 P(x) v P(y)\n", r"P\(x\) v P\(y\)")):
        mln = parse_mln("t = {A}\nP(t)\n" + text)
        with pytest.raises(GroundingError, match=rf":3: formula '{formula}'.*overflow"):
            query(mln, None, queries=("P",), method=method, **options_for(method, seed=0))
    fine = parse_mln("t = {A}\nP(t)\n1e200 P(x)\n-1e200 P(x)\n")
    assert query(fine, None, queries=("P",))["P(A)"] == pytest.approx(0.5)


def test_exact_allocates_per_component_and_skips_the_unasked():
    # 3000 people with two evidence atoms: a full-size column array per component (n^2 in all)
    # took over a minute; components no query reads are not enumerated (they only scale Z)
    from mlnplan.api import parse_db, parse_mln

    n = 2000
    mln = parse_mln(f"person = {{1,...,{n}}}\nS(person)\nC(person)\n1.5 S(x) => C(x)\n"
                    "0.3 S(x) ^ C(x)\n")
    [ev] = parse_db("S(1)\nC(2)\n", mln)
    net = ground(mln, ev, queries=("S", "C"), closed_world=False, context=False)
    r = infer(net, queries=("C(7)", "S(1)", "C(1)"))
    e, f = math.exp(1.5), math.exp(0.3)
    # worlds of (S, C) for one person: 00: e, 01: e, 10: 1, 11: e * f
    assert r["C(7)"] == pytest.approx((e + e * f) / (2 * e + 1 + e * f), abs=1e-12)
    assert r["C(1)"] == pytest.approx(e * f / (1 + e * f), abs=1e-12)
    assert r.diagnostics["skipped_components"] == n - 3 and r.diagnostics["log_z"] is None
    full = infer(net)
    assert full.diagnostics["log_z"] is not None and "skipped_components" not in full.diagnostics
    assert full["C(7)"] == pytest.approx(r["C(7)"], abs=1e-12)
