"""Exact inference on one component by summing small tables instead of evaluating every row in
every world.

:mod:`mlnplan.inference.exact` evaluates each factor row in each world of a component: the cost
is (worlds) x (rows) x (slots). But a row reads only a few of the component's free variables
(its unknown binary atoms and mutex blocks), and its truth depends only on whether each of the
atoms it reads is true. With the row's ``k`` unknown atoms as indicators ``x_1 .. x_k`` (atom
``i`` is state ``s_i`` of variable ``v_i``: 1 of a binary atom, its position in a block), the
row's value is a multilinear polynomial in them,

    f(x) = Σ_{S ⊆ {1..k}} Δ_S Π_{i ∈ S} x_i,     Δ_S = Σ_{T ⊆ S} (-1)^{|S - T|} f(1_T)

(the Möbius transform of its ``2^k`` truth values, evaluated once per row with the evidence in
the other slots). Each term ``Δ_S Π x_i`` is a table entry over the variables of ``S`` at their
states, so every row becomes a few scatter-adds into tables indexed by sets of variables (a
term whose atoms are two different states of one block is zero and is dropped). The component's
log-weight tensor, one axis per variable, is the broadcast sum of those tables, the unary tables
of soft evidence and the constant; hard rows are summed the same way as counts of violated rows
(a world is possible when its count is zero). Marginals are sums of the normalised tensor over
every axis but the atom's variable.

The cost is O(rows x 2^k) for the tables and O(worlds x tables) for the tensor, against
O(worlds x rows x slots) for enumeration: the plan model's part A (four 18-22-sense blocks,
550 rows of up to four atoms, 128,304 worlds): the dialogue turn that teaches "Boil water.
Pour the water into the cup." went from 2.05 s to 0.14 s (benchmarks/dialogue.py).
:func:`factored_marginals` returns ``None`` where it does not pay or does not apply (formula
queries, rows with many unknown atoms) and exact inference enumerates instead.
``tests/test_inference_factored.py`` checks it against enumeration on random networks.
"""

from __future__ import annotations

import numpy as np

__all__ = ["factored_marginals"]

#: Rows with more unknown atoms than this are left to enumeration (2^k truth values each).
MAX_ROW_UNKNOWNS = 12
#: Below this many cells (worlds x row slots) enumeration is left to do the work: the tables'
#: fixed Python cost (about a millisecond) is more than a small component's enumeration, and
#: 10^4 two-atom components (smokers with sparse evidence) took twice as long.
MIN_ENUMERATION_COST = 1 << 14


def _variables(comp):
    """Domain sizes, and the sorted unknown atoms of ``comp`` with each one's variable and
    state (1 for a binary atom, its position in its block)."""
    sizes = [2] * int(comp.binary.shape[0])
    ids = [comp.binary.astype(np.int64)]
    vs = [np.arange(len(sizes), dtype=np.int64)]
    ss = [np.ones(len(sizes), dtype=np.int64)]
    for block, exact in comp.blocks:
        vs.append(np.full(block.shape[0], len(sizes), dtype=np.int64))
        ss.append(np.arange(block.shape[0], dtype=np.int64))
        ids.append(np.asarray(block, dtype=np.int64))
        sizes.append(int(block.shape[0]) + (0 if exact else 1))
    ids, vs, ss = np.concatenate(ids), np.concatenate(vs), np.concatenate(ss)
    order = np.argsort(ids, kind="stable")
    return sizes, (ids[order], vs[order], ss[order])


def _lookup(var, atoms):
    """Variable (-1: not unknown) and state of every atom id in ``atoms``."""
    ids, vs, ss = var
    pos = np.minimum(np.searchsorted(ids, atoms), max(ids.shape[0] - 1, 0))
    inside = ids[pos] == atoms if ids.shape[0] else np.zeros(atoms.shape, dtype=bool)
    return np.where(inside, vs[pos], -1), np.where(inside, ss[pos], 0)


def _row_terms(batch, base, var, hard):
    """Yield (variables, states, values) of the Möbius terms of every row of ``batch``: arrays of
    shape (n_terms, m), (n_terms, m), (n_terms,) per set size m, and the sum of the constant
    terms (m = 0). ``None`` when a row has too many unknown atoms."""
    atoms = batch.atoms
    n_rows, n_slots = atoms.shape
    v_of, s_of = _lookup(var, atoms)
    free = v_of >= 0
    # one unknown slot per distinct atom: a row that reads an atom twice has one indicator
    for c in range(1, n_slots):
        dup = (atoms[:, :c] == atoms[:, c:c + 1]).any(axis=1)
        free[:, c] &= ~dup
    constant = 0.0
    terms = []
    patterns, inverse = np.unique(free, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    for p, pattern in enumerate(patterns):
        rows = np.flatnonzero(inverse == p)
        slots = np.flatnonzero(pattern)
        k = slots.shape[0]
        if k > MAX_ROW_UNKNOWNS:
            return None
        vals = np.broadcast_to(base[atoms[rows]], (2 ** k, rows.shape[0], n_slots)).copy()
        bits = (np.arange(2 ** k)[:, None] >> np.arange(k)) & 1  # (2^k, k)
        for i, c in enumerate(slots):
            same = atoms[rows] == atoms[rows, c][:, None]  # the atom's other slots, if any
            vals[:, :, :] = np.where(same[None, :, :], bits[:, i][:, None, None], vals)
        t = batch.compiled.evaluate(vals)  # (2^k, n_rows of the pattern)
        f = (t < 1.0).astype(float) if hard else t * batch.weights[rows][None, :]
        # Möbius transform over the subset lattice of the k indicators
        f = f.reshape((2,) * k + (rows.shape[0],))
        for i in range(k):
            axis = k - 1 - i  # bit i of the world number is axis k-1-i of the reshape
            hi = [slice(None)] * (k + 1)
            lo = [slice(None)] * (k + 1)
            hi[axis], lo[axis] = 1, 0
            f[tuple(hi)] -= f[tuple(lo)]
        f = f.reshape(2 ** k, rows.shape[0])
        constant += float(f[0].sum())
        for mask in range(1, 2 ** k):
            chosen = slots[[i for i in range(k) if mask >> i & 1]]
            vs, ss = v_of[rows][:, chosen], s_of[rows][:, chosen]
            terms.append((vs, ss, f[mask]))
    return constant, terms


def _add_terms(tables, terms, sizes):
    """Scatter-add terms into ``tables`` ({sorted variable tuple: ndarray})."""
    for vs, ss, vals in terms:
        keep = vals != 0.0
        if vs.shape[1] > 1:
            # sorted by variable; two atoms of one variable are two states of a block, never
            # both true (a row's atoms are distinct): the term is zero
            order = np.argsort(vs, axis=1, kind="stable")
            vs = np.take_along_axis(vs, order, axis=1)
            ss = np.take_along_axis(ss, order, axis=1)
            keep &= ~(vs[:, 1:] == vs[:, :-1]).any(axis=1)
        if not keep.any():
            continue
        vs, ss, vals = vs[keep], ss[keep], vals[keep]
        keys, inv = np.unique(vs, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        for q, key in enumerate(keys):
            rows = np.flatnonzero(inv == q)
            variables = tuple(int(v) for v in key)
            table = tables.get(variables)
            if table is None:
                table = tables[variables] = np.zeros([sizes[v] for v in variables])
            np.add.at(table, tuple(ss[rows].T), vals[rows])


def factored_marginals(net, comp, targets, *, cost=None, base=None):
    """``(z, top, numerators)`` of one component, as
    :func:`mlnplan.inference.exact._component_marginals` returns them, or ``None`` where this
    method does not apply (a ground-formula query, a row with more than
    :data:`MAX_ROW_UNKNOWNS` unknown atoms) or, given ``cost`` (enumeration's estimated work),
    would not be cheaper. ``base``: ``net.evidence`` with NaN as 0 (computed when not given;
    exact inference passes it once for all components, else the cost is quadratic).

    Raises
    ------
    HardConstraintViolation
        No world of the component satisfies the hard formulas.
    """
    from mlnplan.errors import HardConstraintViolation

    if any(t.atom_id is None for t in targets):
        return None
    if cost is not None and cost < MIN_ENUMERATION_COST:
        return None  # a small component: enumerating it costs less than building tables
    sizes, var = _variables(comp)
    if base is None:  # the evidence with unknown atoms at 0; pass it in for many components
        base = np.nan_to_num(net.evidence, nan=0.0)
    soft, hard = {}, {}
    offset, violated = 0.0, 0.0
    work = 0
    for b in comp.batches:
        got = _row_terms(b, base, var, b.hard)
        if got is None:
            return None
        constant, terms = got
        work += sum(vals.shape[0] for _, _, vals in terms)
        if b.hard:
            violated += constant
            _add_terms(hard, terms, sizes)
        else:
            offset += constant
            _add_terms(soft, terms, sizes)
    n_worlds = int(np.prod(sizes, dtype=object))
    if cost is not None and n_worlds * (len(soft) + len(hard) + len(sizes) + 2) + work > cost:
        return None
    ndim = len(sizes)

    def spread(tables):
        total = np.zeros(sizes)
        for variables, table in tables.items():
            shape = [1] * ndim
            for v in variables:
                shape[v] = sizes[v]
            total += table.reshape(shape)
        return total

    lw = spread(soft) + offset
    for a, p in zip(comp.prior.tolist(), net.prior[comp.prior].tolist()):
        v, s = (int(x[0]) for x in _lookup(var, np.array([a], dtype=np.int64)))
        with np.errstate(divide="ignore"):
            unary = np.where(np.arange(sizes[v]) == s, np.log(p), np.log1p(-p))
        shape = [1] * ndim
        shape[v] = sizes[v]
        lw = lw + unary.reshape(shape)
    if hard or violated > 0.5:
        lw[spread(hard) + violated > 0.5] = -np.inf
    top = float(lw.max())
    if top == -np.inf:
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    p = np.exp(lw - top)
    z = float(p.sum())
    per_var = {}
    num = np.empty(len(targets))
    tv, ts = _lookup(var, np.array([t.atom_id for t in targets], dtype=np.int64))
    for i, (v, s) in enumerate(zip(tv.tolist(), ts.tolist())):
        if v not in per_var:
            per_var[v] = p.sum(axis=tuple(a for a in range(ndim) if a != v))
        num[i] = per_var[v][s]
    return z, top, num
