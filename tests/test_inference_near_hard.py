"""Samplers on near-deterministic soft formulas (pracmln writes probability 0 as logx(0) = -100).

A hard equivalence over more atoms than a joint move covers, ``A(p) <=> EXIST g B(p, g)`` with
eight ``g``, and ``logx(0) B(p, g)``: every ``B`` is all but impossible, so ``A`` is too. A chain
started in a world that satisfies only the hard formula (``A`` and one ``B`` true) cannot leave
it one atom or one small row at a time: every chain answered P(A) = 1.0 with no warning, where
exact inference gives 0.
"""

import pytest

import mlnplan

MODEL = """
dp = {P}
dg = {G1, G2, G3, G4, G5, G6, G7, G8}
A(dp)
B(dp, dg)
A(p) <=> (EXIST g (B(p, g))).
logx(0) B(p, g)
"""


@pytest.mark.parametrize("method", ["mcsat", "gibbs"])
def test_samplers_start_where_near_deterministic_formulas_hold(method):
    mln = mlnplan.parse_mln(MODEL)
    exact = mlnplan.query(mln, None, queries=["A"], method="exact").marginals
    assert list(exact.values()) == [pytest.approx(0.0, abs=1e-9)]
    for seed in range(3):
        got = mlnplan.query(mln, None, queries=["A"], method=method, seed=seed).marginals
        assert list(got.values()) == [pytest.approx(0.0, abs=1e-3)], (method, seed)


def test_a_near_deterministic_start_that_cannot_hold_is_still_a_start():
    # two -100 formulas that contradict each other: no start satisfies both; sampling still runs
    # and gives the exact answer 1/2 (the two worlds of P(A) have the same weight)
    mln = mlnplan.parse_mln("dp = {P}\nA(dp)\nlogx(0) A(p)\nlogx(0) !A(p)\n")
    got = mlnplan.query(mln, None, queries=["A"], method="mcsat", seed=0).marginals
    assert list(got.values()) == [pytest.approx(0.5, abs=0.1)]
