"""Exact inference on a component whose only free variable is one mutex block.

A component of a ground network whose unknown atoms are the ``k`` atoms of one mutex block (and
no other unknown atom, no soft evidence) has ``k`` worlds (``k + 1`` for an at-most-one block):
"atom ``j`` of the block is true, the others false" (and "none"). Enumerating them as a
(k, n_columns) matrix and evaluating every factor row in every world costs
O(k x (number of rows)); but a row's truth differs from its truth in the *base* world (every
block atom false) only in the worlds whose true atom the row reads. So each row is evaluated
once in the base world and once per block atom it reads, and the log-weight of world ``j`` is

    lw[j] = Σ_rows w_r t_r(base) + Σ_{rows r reading atom j} w_r (t_r(world j) - t_r(base)),

a scatter-add over the rows' cells: O(k + number of cells). Hard rows count the rows false in
each world the same way (a world is possible when none is). Ground-formula queries are
evaluated the same way. The result is the same distribution :func:`mlnplan.inference.exact`
enumerates (``tests/test_inference_block.py`` compares the two on random networks); this is what
makes a posterior over thousands of mutually exclusive hypotheses (one block, a weight per
hypothesis) cost milliseconds.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, Atom, Constant, WeightedFormula, Or
>>> from mlnplan.grounding import ground
>>> from mlnplan.inference import infer
>>> c = lambda n: Atom("h", (Constant(n),))
>>> mln = MLN(predicates=(Predicate("h", (Argument("t", "!"),)),), domains=(("t", ("A", "B", "C")),),
...           formulas=(WeightedFormula(c("A"), 0.6931471805599453), WeightedFormula(Or((c("B"), c("C"))), 0.0)))
>>> {str(a): round(p, 4) for a, p in infer(ground(mln, None, queries=("h",)), method="exact").marginals.items()}
{'h(A)': 0.5, 'h(B)': 0.25, 'h(C)': 0.25}
"""

from __future__ import annotations

import numpy as np

from mlnplan.inference.numeric import logsumexp, softmax

__all__ = ["is_single_block", "block_marginals"]


def is_single_block(comp) -> bool:
    """Whether ``comp`` (a :class:`~mlnplan.inference.components.Component`) is one mutex block
    and nothing else free: no binary atom, no soft-evidence atom."""
    return comp.binary.shape[0] == 0 and len(comp.blocks) == 1 and comp.prior.shape[0] == 0


def _cells(rows_atoms: np.ndarray, ids: np.ndarray):
    """The (row, block position) pairs of a row-atom array, each pair once.

    ``rows_atoms``: (n_rows, n_slots) atom ids; ``ids``: the block's atom ids. Returns the row
    index and the block position (index into ``ids``) of every block atom a row reads (an atom
    read twice by a row counts once).
    """
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    pos = np.searchsorted(sorted_ids, rows_atoms)
    pos = np.minimum(pos, sorted_ids.shape[0] - 1)
    inside = sorted_ids[pos] == rows_atoms
    r, s = np.nonzero(inside)
    j = order[pos[r, s]]
    if rows_atoms.shape[1] > 1 and r.size:
        key = np.unique(r * ids.shape[0] + j)
        r, j = key // ids.shape[0], key % ids.shape[0]
    return r, j


def _with_atom_on(values: np.ndarray, rows_atoms: np.ndarray, r: np.ndarray, atom: np.ndarray) -> np.ndarray:
    """Slot values of rows ``r`` with ``atom`` (one per pair) true and the other block atoms as
    in ``values`` (false)."""
    v = values[r].copy()
    v[rows_atoms[r] == atom[:, None]] = 1.0
    return v


def block_marginals(net, comp, targets):
    """``(z, top, numerators)`` of one single-block component, as
    :func:`mlnplan.inference.exact._component_marginals` returns them: ``exp(top) * z`` is the
    component's partition function and ``numerators[i] / z`` the marginal of ``targets[i]``.

    Raises
    ------
    HardConstraintViolation
        When no world satisfies the hard formulas.
    """
    from mlnplan.errors import HardConstraintViolation

    ids, exhaustive = comp.blocks[0]
    ids = np.asarray(ids, dtype=np.int64)
    k = ids.shape[0]
    base = np.nan_to_num(net.evidence, nan=0.0)  # every block atom false: the "none" world
    base_lw = 0.0
    delta = np.zeros(k)
    false_base = 0
    false_delta = np.zeros(k, dtype=np.int64)
    for b in comp.batches:
        values = base[b.atoms]
        t0 = b.compiled.evaluate(values)
        r, j = _cells(b.atoms, ids)
        t1 = b.compiled.evaluate(_with_atom_on(values, b.atoms, r, ids[j])) if r.size else np.zeros(0)
        if b.hard:
            bad0 = t0 < 1.0
            false_base += int(bad0.sum())
            change = (t1 < 1.0).astype(np.int64) - bad0[r].astype(np.int64)
            false_delta += np.bincount(j, weights=change, minlength=k).astype(np.int64)
        else:
            base_lw += float(np.dot(b.weights, t0))
            delta += np.bincount(j, weights=b.weights[r] * (t1 - t0[r]), minlength=k)
    lw = base_lw + delta
    lw[false_base + false_delta > 0] = -np.inf
    if not exhaustive:  # the world with no atom of the block true
        lw = np.append(lw, base_lw if false_base == 0 else -np.inf)
    log_z = float(logsumexp(lw))
    if log_z == -np.inf:
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    p = softmax(lw)  # the worlds' probabilities: z = 1, top = log Z
    position = {int(a): n for n, a in enumerate(ids.tolist())}
    num = np.empty(len(targets))
    for n, t in enumerate(targets):
        if t.atom_id is not None:
            num[n] = p[position[int(t.atom_id)]]
        else:
            num[n] = _formula_numerator(t, base, ids, p)
    return 1.0, log_z, num


def _formula_numerator(t, base: np.ndarray, ids: np.ndarray, p: np.ndarray) -> float:
    """Σ_worlds p(world) value(world) of a ground-formula target (base value except in the
    worlds of the block atoms it reads)."""
    if t.constant is not None:
        return float(t.constant) * float(p.sum())
    fids = np.asarray(t.ids, dtype=np.int64)[None, :]
    values = base[fids]
    v0 = float(t.compiled.evaluate(values)[0])
    r, j = _cells(fids, ids)
    if not r.size:
        return v0 * float(p.sum())
    v1 = t.compiled.evaluate(_with_atom_on(values, fids, r, ids[j]))
    return v0 * float(p.sum()) + float(np.dot(p[j], v1 - v0))
