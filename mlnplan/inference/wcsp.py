"""Exact MAP as a weighted constraint satisfaction problem, solved by toulbar2 (``pytoulbar2``).

The network is split into its connected components (:mod:`mlnplan.inference.components`);
a component with at most :data:`ENUMERATE_WORLDS` worlds is enumerated (as ``exact-map`` does),
a larger one becomes a cost function network: one variable per unknown atom outside the mutex
blocks (two values) and one per open block (``k`` values for an exactly-one block of ``k``
atoms, ``k + 1`` for at-most-one, so every solution respects the blocks); one cost table per
ground factor over the variables of its unknown atoms — a soft factor with weight ``w > 0``
costs ``w * (1 - truth)``, one with ``w < 0`` costs ``|w| * truth``, a hard one forbids the
assignments where it is not true; soft evidence adds ``-log p`` / ``-log(1 - p)``. The tables are
evaluated with the factor's compiled formula on every assignment at once (numpy), and toulbar2
(Cooper, de Givry, Schiex et al.; branch and bound with soft arc consistency) finds the assignment
of least cost and proves it optimal. Costs are kept to :data:`RESOLUTION` decimals.

pracmln's ``WCSPInference`` solves the same problem with toulbar2 0.9.7 as a separate program
(it writes the network to a file); here the solver runs in-process, from PyPI's ``pytoulbar2``
(an optional extra: ``pip install 'mlnplan[wcsp]'``), imported only when the method runs.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> x = Variable("x")
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A", "B")),),
...           formulas=(WeightedFormula(Atom("P", (x,)), 1.0),))
>>> wcsp_map(ground(mln, None, queries=("P",))).as_dict()
{'map': {'P(A)': 1, 'P(B)': 1}}
"""

from __future__ import annotations

import math
import time

import numpy as np

from mlnplan.errors import HardConstraintViolation, InvalidOptionError, TooManyWorldsError
from mlnplan.inference.components import decompose, isolated_probability
from mlnplan.inference.maxwalksat import best_world
from mlnplan.inference.result import Result
from mlnplan.inference.targets import resolve_targets

#: Components with at most this many worlds are enumerated instead of handed to toulbar2.
ENUMERATE_WORLDS = 2 ** 10
#: Decimals of the costs given to toulbar2 (it works with integer costs).
RESOLUTION = 6
#: Largest cost table of one ground factor (assignments of its unknown atoms).
MAX_TABLE = 2 ** 16


def _solver():
    try:
        import pytoulbar2
    except ImportError:
        raise InvalidOptionError(
            "method 'wcsp' needs the toulbar2 solver: pip install 'mlnplan[wcsp]' (the "
            "pytoulbar2 package); method 'map' (MaxWalkSAT) needs nothing") from None
    return pytoulbar2


def _component_cfn(pytoulbar2, net, comp, time_limit):
    """Solve one component with toulbar2: (assignment as {atom id: value}, cost)."""
    cfn = pytoulbar2.CFN(resolution=RESOLUTION, verbose=-1)
    try:
        return _solve(cfn, net, comp, time_limit)
    except cfn.Contradiction:  # toulbar2 proved, while posting or searching, there is no world
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence "
                                      "(toulbar2 found a contradiction)") from None


def _solve(cfn, net, comp, time_limit):
    var_of, value_of, sizes = {}, {}, []
    for a in comp.binary.tolist():
        var_of[a] = len(sizes)
        value_of[a] = 1
        cfn.AddVariable(f"a{a}", range(2))
        sizes.append(2)
    for b, (ids, ex) in enumerate(comp.blocks):
        k = len(sizes)
        d = ids.shape[0] + (0 if ex else 1)
        cfn.AddVariable(f"b{b}", range(d))
        sizes.append(d)
        for j, a in enumerate(ids.tolist()):
            var_of[a], value_of[a] = k, j
    evidence = np.nan_to_num(net.evidence, nan=0.0)
    hard_cost = 0.0
    for batch in comp.batches:
        for row in range(batch.n_rows):
            slots = batch.atoms[row]
            free = [a for a in dict.fromkeys(slots.tolist()) if a in var_of]
            scope = list(dict.fromkeys(var_of[a] for a in free))
            shape = tuple(sizes[v] for v in scope)
            n = math.prod(shape)
            if n > MAX_TABLE:
                raise TooManyWorldsError(
                    f"wcsp: a ground factor reads {len(free)} unknown atoms ({n} assignments, "
                    f"more than {MAX_TABLE}); use method 'map'")
            assign = np.indices(shape).reshape(len(scope), -1).T  # C order: last varies fastest
            vals = np.broadcast_to(evidence[slots], (n, slots.shape[0])).copy()
            for s, a in enumerate(slots.tolist()):
                if a in var_of:
                    col = assign[:, scope.index(var_of[a])]
                    vals[:, s] = (col == value_of[a])
            t = batch.compiled.evaluate(vals)
            if batch.hard:
                costs = np.where(t < 1.0, np.inf, 0.0)
            else:
                w = float(batch.weights[row])
                costs = w * (1.0 - t) if w >= 0 else -w * t
            if not scope:
                hard_cost += float(costs[0])
                continue
            cfn.AddFunction(scope, costs.tolist())
    for a in comp.prior.tolist():
        p = float(np.clip(net.prior[a], 1e-300, 1 - 1e-16))
        v = var_of[a]
        on = np.arange(sizes[v]) == value_of[a]
        cfn.AddFunction([v], np.where(on, -math.log(p), -math.log1p(-p)).tolist())
    if math.isinf(hard_cost):
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    out = cfn.Solve(timeLimit=int(math.ceil(time_limit)) if time_limit else 0)
    if not out:
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence "
                                      "(toulbar2 found no solution)")
    solution, cost = out[0], float(out[1])
    assignment = {a: float(solution[var_of[a]] == value_of[a]) for a in var_of}
    return assignment, cost + hard_cost


def wcsp_map(net, *, queries=None, time_limit=None) -> Result:
    """The most probable world, exact, by toulbar2 on each connected component (module
    docstring).

    Parameters
    ----------
    net : GroundNetwork
    queries : optional
        What to report (default: the network's queries, else every unknown atom).
    time_limit : float, optional
        Seconds toulbar2 may spend per component (``None``: until optimality is proven); a
        search stopped by it returns the best world found, and ``diagnostics["optimal"]`` is
        ``False``.
    """
    t0 = time.perf_counter()
    from mlnplan.inference.exact import check_weights

    check_weights(net)  # costs are sums of weights: they must stay finite
    targets = resolve_targets(net, queries)
    dec = decompose(net, linked=[t.ids for t in targets if t.ids is not None])
    base = np.nan_to_num(net.evidence, nan=0.0)
    for b in dec.constant:
        if b.hard and (b.truth(base) < 1.0).any():
            raise HardConstraintViolation("the evidence violates a hard formula (a grounding with "
                                          "no unknown atom is false)")
    world = base.copy()
    solved = 0
    optimal = True
    pytoulbar2 = None
    for comp in dec.components:
        if comp.n_worlds <= ENUMERATE_WORLDS:
            ids, values = best_world(net, comp)
            world[ids] = values
            continue
        if pytoulbar2 is None:
            pytoulbar2 = _solver()
        t_comp = time.perf_counter()
        assignment, _cost = _component_cfn(pytoulbar2, net, comp, time_limit)
        if time_limit and time.perf_counter() - t_comp >= time_limit:
            optimal = False
        ids = np.fromiter(assignment.keys(), dtype=np.int64, count=len(assignment))
        world[ids] = np.fromiter(assignment.values(), dtype=float, count=len(assignment))
        solved += 1
    world[dec.isolated] = (isolated_probability(net, dec) > 0.5).astype(float)
    values = {t.key: float(t.value(world[None, :])[0]) for t in targets}
    return Result(method="wcsp", marginals=values, map=values, world=world,
                  n_ground_atoms=net.n_atoms, n_ground_factors=net.n_factors,
                  seconds=time.perf_counter() - t0,
                  diagnostics={"components": len(dec.components), "toulbar2_components": solved,
                               "optimal": optimal, "log_weight": float(net.log_weight(world))})


__all__ = ["wcsp_map", "ENUMERATE_WORLDS", "RESOLUTION", "MAX_TABLE"]
