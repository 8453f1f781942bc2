"""MaxWalkSAT's large-neighbourhood step (inference/maxwalksat.py: _Search.polish)."""

import numpy as np

from mlnplan.api import parse_db, parse_mln
from mlnplan.grounding import ground
from mlnplan.inference import infer
from mlnplan.inference.maxwalksat import _Search, world_cost

# six people in a chain of friends who all agree on smoking; a weak pull towards smoking.
# All false is a local minimum of single flips (one flip breaks an agreement: +2 -0.5), all
# true is the optimum (-3 in all).
MODEL = "p = {A, B, C, D, E, F}\nS(p)\nQ(p, p)\n2 Q(x, y) => (S(x) <=> S(y))\n0.5 S(x)\n"
CHAIN = "Q(A,B)\nQ(B,C)\nQ(C,D)\nQ(D,E)\nQ(E,F)\n"


def _net():
    mln = parse_mln(MODEL)
    [db] = parse_db(CHAIN, mln)
    return ground(mln, db, queries=("S",), closed_world=True)


def test_polish_moves_a_cluster_that_single_flips_cannot():
    net = _net()
    search = _Search(net, np.random.default_rng(0))
    x = net.base_world()
    x[np.isnan(net.evidence)] = 0.0
    start = world_cost(net, x)
    # every single flip from all-false costs more
    for a in np.flatnonzero(np.isnan(net.evidence)):
        y = x.copy()
        y[a] = 1.0
        assert world_cost(net, y) > start
    got, total = search.polish(x.copy(), start)
    exact = infer(net, method="exact-map")
    assert abs(world_cost(net, got) - world_cost(net, exact.world)) < 1e-9
    assert abs(total - world_cost(net, got)) < 1e-9
    assert got[np.isnan(net.evidence)].min() == 1.0


def test_polish_with_small_neighbourhoods_stays_put_at_a_local_minimum():
    net = _net()
    search = _Search(net, np.random.default_rng(0))
    x = net.base_world()
    x[np.isnan(net.evidence)] = 0.0
    start = world_cost(net, x)
    got, total = search.polish(x.copy(), start, size=1)
    assert total == start and np.array_equal(got, x)
