"""The chain engine's two backends (numpy, numba) and its cluster moves, against exact inference.

The numba sweep (mlnplan.inference.kernels) must make the same moves as the numpy one: both are
checked on the same networks against the exact answer, and the backend a run used is in its
diagnostics. numba is an optional dependency: without it the numba cases skip and every run
is on numpy.
"""

import doctest
import importlib
import sys

import numpy as np
import pytest

from mlnplan.api import parse_db, parse_mln
from mlnplan.grounding import ground
from mlnplan.inference import infer, query
from mlnplan.inference.chains import Chains
from mlnplan.inference.clusters import ClusterMove, components
from mlnplan.inference.kernels import available

chains_module = sys.modules["mlnplan.inference.chains"]
needs_numba = pytest.mark.skipif(not available(), reason="numba is not installed")
SAMPLERS = ("mcsat", "gibbs")

# a mutex block, soft evidence, a hard formula with a joint move, a strong pair, queries of
# every kind: one network that reaches every path of the sweep
MODEL = ("t = {A, B, C}\nc = {R, G}\nP(t)\nQ(t)\nH(t, c!)\n"
         "1.2 P(x) => Q(x)\n-0.7 P(x) ^ P(y)\n0.9 H(x, R) => P(x)\n2.5 Q(x) <=> Q(y)\n"
         "P(x) v Q(x) v H(x, G).\n")
EVIDENCE = "0.7 P(A)\nQ(C)\n"


def _force(monkeypatch, backend):
    monkeypatch.setattr(chains_module, "NUMBA_AFTER_SECONDS", 0.0 if backend == "numba" else
                        float("inf"))


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=needs_numba)])
@pytest.mark.parametrize("method", SAMPLERS)
def test_each_backend_matches_exact(method, backend, monkeypatch):
    _force(monkeypatch, backend)
    mln = parse_mln(MODEL)
    [ev] = parse_db(EVIDENCE, mln)
    queries = ("P", "Q", "H", "P(A) ^ Q(B)")
    exact = query(mln, ev, queries=queries, closed_world=False)
    got = query(mln, ev, queries=queries, closed_world=False, method=method, seed=4)
    assert got.diagnostics["backend"] == backend
    worst = max(abs(got.marginals[k] - p) for k, p in exact.marginals.items())
    assert worst < 0.02, worst
    assert max(abs(p - 0.5) for p in exact.marginals.values()) > 0.2


@needs_numba
def test_numba_sweep_keeps_hard_formulas_and_blocks():
    mln = parse_mln(MODEL)
    [ev] = parse_db(EVIDENCE, mln)
    net = ground(mln, ev, queries=("P", "Q", "H"), closed_world=False)
    c = Chains(net, chains=4, rng=0, backend="numba")
    blocks = [np.asarray(ids) for ids in net.blocks]
    seen = set()
    for _ in range(100):
        c.slice_sweep(c.select())
        c.gibbs_sweep(record=True)
        for g in net.groups:
            assert not g.hard or (g.truth(c.x.astype(float)) == 1).all()
        for ids in blocks:
            assert (c.x[:, ids].sum(axis=1) == 1).all()
        # the kept row codes are the codes of the worlds
        fresh = np.concatenate([t.codes(c.x) for t in c.tables], axis=1)
        assert (fresh == c.codes).all()
        seen.update(map(tuple, c.x.tolist()))
    assert len(seen) > 20


def test_without_numba_the_samplers_run_on_numpy(monkeypatch):
    kernels = sys.modules["mlnplan.inference.kernels"]
    monkeypatch.setattr(kernels, "_AVAILABLE", False)
    monkeypatch.setattr(chains_module, "NUMBA_AFTER_SECONDS", 0.0)
    r = query(parse_mln("t = {A, B}\nP(t)\n1 P(x)\n"), None, queries=("P",), method="gibbs",
              seed=0)
    assert r.diagnostics["backend"] == "numpy"
    assert r["P(A)"] == pytest.approx(np.e / (1 + np.e), abs=0.01)


@pytest.mark.parametrize("labeler", ["clusters", "exact"])
@pytest.mark.parametrize("n", [200, 5000])
def test_components_labels_each_node_with_its_smallest(labeler, n):
    # clusters.components (the samplers' cluster moves) and components.connected_labels (exact
    # inference's split); 150 edges among 5000 nodes takes connected_labels' path for few edges
    # among many nodes (the nodes with edges renumbered)
    from mlnplan.inference.components import connected_labels

    rng = np.random.default_rng(0)
    u, v = rng.integers(0, n, 150), rng.integers(0, n, 150)
    lab = components(u, v, n) if labeler == "clusters" else connected_labels(n, u, v)
    # an independent union-find
    parent = list(range(n))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b in zip(u.tolist(), v.tolist()):
        parent[find(a)] = find(b)
    groups: dict = {}
    for a in range(n):
        groups.setdefault(find(a), []).append(a)
    expect = np.empty(n, dtype=np.int64)
    for members in groups.values():
        expect[members] = min(members)
    assert (lab == expect).all()


def test_cluster_moves_stay_in_the_slice():
    # every flip keeps each selected row (and each hard row) true in its weight's direction
    mln = parse_mln("t = {A, B, C, D}\nP(t)\nQ(t)\n2 P(x) <=> P(y)\n1 P(x) => Q(x)\n"
                    "-1 Q(x) ^ Q(y)\n")
    net = ground(mln, None, queries=("P", "Q"))
    c = Chains(net, chains=6, rng=1)
    move = ClusterMove(c)
    assert move.useful
    flipped = 0
    want = np.where(c.hard, 1, c.weight > 0)
    for _ in range(50):
        selected = c.select()
        flipped += move(selected)
        truth = c.truth[c.codes + c.offset]
        assert not (selected & (truth != want)).any()
        fresh = np.concatenate([t.codes(c.x) for t in c.tables], axis=1)
        assert (fresh == c.codes).all()
        c.gibbs_sweep()
    assert flipped > 20


@pytest.mark.parametrize("name", ["mlnplan.inference.kernels", "mlnplan.inference.clusters"])
def test_docstring_examples(name):
    failed, attempted = doctest.testmod(importlib.import_module(name))
    assert attempted > 0 and failed == 0
