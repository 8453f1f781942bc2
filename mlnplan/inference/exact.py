"""Exact inference by enumerating worlds — in chunks, as matrices, block by block.

The free variables of a network are its unknown atoms outside mutex blocks (two values each) and
its open blocks (``k`` values for an exactly-one block of ``k`` atoms, ``k + 1`` for at-most-one).
World number ``n`` is decoded in mixed radix, so a chunk of worlds is built with a few integer
operations as a (n_chunk, n_columns) float matrix over the atoms that matter (unknown atoms plus
those the factors and queries read). Every batch of factor groups with one formula skeleton
(:mod:`mlnplan.grounding.batches`) is evaluated on the whole chunk at once
(``compiled.evaluate(W[:, batch.atoms])``, shape (n_chunk, n_rows)); hard groundings that
are not true give the world weight zero; soft-evidence atoms multiply it by ``p`` or ``1 - p``.
Marginals are accumulated with a running log-sum-exp, so chunks never overflow.

The network is first split into independent connected components
(:mod:`mlnplan.inference.components`); each is enumerated on its own, so the cost is the sum of
the components' world counts, not their product. A component that is one mutex block and
nothing else is solved without the world matrix (:mod:`mlnplan.inference.block_exact`); one
whose rows read few unknown atoms each, by summing small per-row tables where that is cheaper
than evaluating every row in every world (:mod:`mlnplan.inference.factored`). If
the largest component has more than ``max_worlds`` worlds (default ``2**22``) it raises
:class:`~mlnplan.errors.TooManyWorldsError` before doing any work.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Or, Variable
>>> from mlnplan.grounding import ground
>>> x = Variable("x")
>>> mln = MLN(predicates=(Predicate("h", (Argument("t"),)), Predicate("s", (Argument("t"),))),
...           domains=(("t", ("A",)),),
...           formulas=(WeightedFormula(Or((Atom("h", (x,)), Atom("s", (x,)))), None, hard=True),))
>>> r = exact_marginals(ground(mln, None, queries=("h",)), queries=None)
>>> round(r.marginals[next(iter(r.marginals))], 6)
0.666667
"""

from __future__ import annotations

import math
import time

import numpy as np

from mlnplan.errors import GroundingError, HardConstraintViolation, TooManyWorldsError
from mlnplan.inference.block_exact import block_marginals, is_single_block
from mlnplan.inference.components import decompose, isolated_probability
from mlnplan.inference.factored import factored_marginals
from mlnplan.inference.result import Result
from mlnplan.inference.targets import resolve_targets

DEFAULT_MAX_WORLDS = 2 ** 22
_CHUNK_ELEMENTS = 2 ** 22  # floats per intermediate array of a chunk (32 MiB)


def describe_count(n: int) -> str:
    """``n`` for messages: exact up to a million, then ``4.19e+06``, beyond float range
    ``about 10^2709269`` (``n`` is a Python integer that can be as large as ``2 ** 9_000_000``;
    ``float(n)`` would raise OverflowError, ``math.log10`` takes integers of any size)."""
    n = int(n)
    if n <= 10 ** 6:
        return str(n)
    if n.bit_length() < 1000:
        return f"{float(n):.3g}"
    return f"about 10^{int(math.log10(n))}"


def count_worlds(net, linked=()) -> int:
    """Number of worlds exact inference enumerates: the sum over the connected components.

    ``linked``: arrays of atom ids read by ground-formula queries, which join components.
    """
    return sum(c.n_worlds for c in decompose(net, linked=linked).components)


class _Columns:
    """``columns[atom_ids]``: the column of each atom id among the sorted ``cols``."""

    __slots__ = ("cols",)

    def __init__(self, cols: np.ndarray):
        self.cols = cols

    def __getitem__(self, ids):
        ids = np.asarray(ids, dtype=np.int64)
        return np.searchsorted(self.cols, ids) if ids.ndim else int(np.searchsorted(self.cols, ids))


def check_weights(net) -> None:
    """Refuse soft weights whose sum overflows: log-weights of worlds are sums of weights, and
    ``1e308 P(x)`` twice made exact inference print NaN and exact MAP return a world that is
    not the most probable. The limit is 1e300 for the sum of |weight| over every ground factor
    (soft evidence included); the message names the formula that contributes most, by file,
    line and text (``MLN.formula_label``), as the grounder's messages do.

    Raises
    ------
    GroundingError
    """
    from mlnplan.grounding.clauseform import formula_label

    soft = [g for g in net.groups if not g.hard]
    with np.errstate(over="ignore", invalid="ignore"):
        sizes = np.array([g.atoms.shape[0] for g in soft], dtype=float)
        weights = np.abs(np.array([g.weight for g in soft], dtype=float))
        terms = np.where(sizes > 0, weights * sizes, 0.0)
        unknown = np.isnan(net.evidence)
        p = np.clip(net.prior[unknown & ~np.isnan(net.prior)], 1e-300, 1 - 1e-16)
        prior = float(np.abs(np.log(p) - np.log1p(-p)).sum())
    with np.errstate(over="ignore", invalid="ignore"):
        total = float(terms.sum()) + prior
    if math.isfinite(total) and total <= MAX_WEIGHT_SUM:
        return
    g = soft[int(np.nanargmax(terms))] if terms.size and np.any(sizes > 0) else None
    where = (f"{formula_label(net, g)}: weight {g.weight:g} x {g.n_groundings} groundings"
             if g is not None else "soft evidence")
    raise GroundingError(f"{where}: the weights of the network add up to {total:g}, more than "
                         f"{MAX_WEIGHT_SUM:g}, where sums of weights overflow; use smaller weights, "
                         "or a hard formula (a trailing '.') for a constraint")


#: The most the |weights| of all ground factors may add up to (float64 ends near 1.8e308).
MAX_WEIGHT_SUM = 1e300


class _Enumeration:
    """One component's free variables and compact world columns, ready to enumerate."""

    def __init__(self, net, comp, atom_ids=(), formula_ids=()):
        self.n_worlds = comp.n_worlds
        needed = [comp.binary, *(ids for ids, _ in comp.blocks),
                  *(b.atoms.reshape(-1) for b in comp.batches),
                  np.asarray(list(atom_ids), dtype=np.int64), *formula_ids]
        cols = np.unique(np.concatenate([np.asarray(x, dtype=np.int64) for x in needed]))
        # atom id -> column by binary search over the component's atoms: a full-size array per
        # component was n_atoms x n_components (3000 people: a minute)
        self.columns = _Columns(cols)
        self.cols = cols
        self.base = np.nan_to_num(net.evidence[cols], nan=0.0)
        self.binary = self.columns[comp.binary]
        self.blocks = [(self.columns[ids], ex) for ids, ex in comp.blocks]
        self.groups = [(self.columns[b.atoms], b) for b in comp.batches]
        self.prior_cols = self.columns[comp.prior]
        p = net.prior[comp.prior]
        with np.errstate(divide="ignore"):
            self.log_p, self.log_q = np.log(p), np.log1p(-p)
        width = max([cols.shape[0]] + [a.size for a, _ in self.groups] + [1])
        # a power of two, so the low bits of the world number repeat identically in every chunk
        self.chunk = 1 << int(np.log2(max(1, min(2 ** 16, _CHUNK_ELEMENTS // width))))

    def chunks(self):
        """Yield (worlds, log_weights) for consecutive chunks of world numbers."""
        nb = self.binary.shape[0]
        low = min(nb, self.chunk.bit_length() - 1)  # bits that vary inside a chunk
        template = np.empty((min(self.chunk, self.n_worlds), self.base.shape[0]))
        template[:] = self.base
        if low:
            pattern = np.arange(template.shape[0], dtype=np.int64)[:, None] >> np.arange(low)
            template[:, self.binary[:low]] = pattern & 1
        high_cols = self.binary[low:]
        high_shifts = np.arange(low, nb, dtype=np.int64)
        for start in range(0, self.n_worlds, self.chunk):
            idx = np.arange(start, min(start + self.chunk, self.n_worlds), dtype=np.int64)
            w = template[:idx.shape[0]].copy()
            if high_cols.size:
                # high_cols is only non-empty when low == log2(chunk): these bits are the same
                # for the whole chunk
                w[:, high_cols] = (start >> high_shifts) & 1
            rest = idx >> nb if nb < 63 else np.zeros_like(idx)
            for cols, exact in self.blocks:
                k = cols.shape[0] + (0 if exact else 1)
                state = rest % k
                rest = rest // k
                w[:, cols] = state[:, None] == np.arange(cols.shape[0])
            yield w, self.log_weights(w)

    def log_weights(self, w):
        lw = np.zeros(w.shape[0])
        for cols, b in self.groups:
            t = b.compiled.evaluate(w[:, cols])
            if b.hard:
                lw[(t < 1.0).any(axis=1)] = -np.inf
            else:
                lw += np.einsum("ij,j->i", t, b.weights)  # einsum: no BLAS threads
        if self.prior_cols.size:
            on = w[:, self.prior_cols] >= 0.5
            lw += np.where(on, self.log_p, self.log_q).sum(axis=1)
        return lw


def _prepare(net, queries, max_worlds):
    """Targets, the decomposition, and each target's component (-1: fixed, -2: isolated)."""
    check_weights(net)
    targets = resolve_targets(net, queries)
    unknown = np.isnan(net.evidence)
    linked = [t.ids for t in targets if t.ids is not None]
    dec = decompose(net, linked=linked)
    base = np.nan_to_num(net.evidence, nan=0.0)
    for b in dec.constant:
        if b.hard and (b.truth(base) < 1.0).any():
            raise HardConstraintViolation("the evidence violates a hard formula (a grounding with "
                                          "no unknown atom is false)")
    limit = DEFAULT_MAX_WORLDS if max_worlds is None else int(max_worlds)
    if dec.components and dec.components[0].n_worlds > limit:
        raise TooManyWorldsError(
            f"exact inference would enumerate {describe_count(dec.components[0].n_worlds)} worlds "
            "in the "
            f"largest connected component ({len(dec.components)} components), more than the "
            f"limit of {limit} (raise max_worlds / --max-worlds, add evidence, or use another "
            "method)")
    isolated = set(dec.isolated.tolist())
    where = []
    for t in targets:
        ids = [t.atom_id] if t.atom_id is not None else (list(t.ids) if t.ids is not None else [])
        free = [i for i in ids if unknown[i]]
        if not free:
            where.append(-1)
        elif t.atom_id is not None and t.atom_id in isolated:
            where.append(-2)
        else:
            where.append(int(dec.label[free[0]]))
    return targets, dec, where, base


def exact_marginals(net, *, queries=None, max_worlds=None) -> Result:
    """Exact marginal probabilities of the query atoms and ground formulas.

    ``max_worlds``: the most worlds of one connected component (default ``2**22``).
    """
    t0 = time.perf_counter()
    targets, dec, where, base = _prepare(net, queries, max_worlds)
    marg = {}
    iso_p = dict(zip(dec.isolated.tolist(), isolated_probability(net, dec).tolist()))
    for t, c in zip(targets, where):
        if c == -1:
            marg[t.key] = float(t.value(base[None, :])[0])
        elif c == -2:
            marg[t.key] = iso_p[t.atom_id]
    log_z = 0.0
    by_component: dict[int, list[int]] = {}  # one pass: a scan per component was quadratic
    for k, w in enumerate(where):
        by_component.setdefault(w, []).append(k)
    # components of one binary atom (the usual bulk of a big network) are solved together
    single = [c for c, comp in enumerate(dec.components)
              if comp.binary.shape[0] == 1 and not comp.blocks
              and all(targets[k].atom_id is not None for k in by_component.get(c, []))]
    if single:
        p_on, logz_single = _single_atom_components(net, [dec.components[c] for c in single])
        log_z += float(logz_single.sum())
        for c, p in zip(single, p_on.tolist()):
            for k in by_component.get(c, []):
                marg[targets[k].key] = p  # the component's only free atom
    solved = set(single)
    skipped = 0
    for c, comp in enumerate(dec.components):
        if c in solved:
            continue
        mine = by_component.get(c, [])
        if not mine:  # nothing asked about it: it only scales Z
            skipped += 1
            continue
        # one mutex block and nothing else free: k worlds, each row evaluated once per atom;
        # else the rows' small tables summed (factored), where that is cheaper than
        # evaluating every row in every world, or enumeration
        asked = [targets[k] for k in mine]
        if is_single_block(comp):
            z, top, num = block_marginals(net, comp, asked)
        else:
            got = factored_marginals(net, comp, asked, cost=enumeration_cost(comp), base=base)
            z, top, num = got if got is not None else _component_marginals(net, comp, asked)
        log_z += top + np.log(z)
        for k, v in zip(mine, num / z):
            marg[targets[k].key] = float(v)
    marg = {t.key: marg[t.key] for t in targets}
    return Result(method="exact", marginals=marg, n_ground_atoms=net.n_atoms,
                  n_ground_factors=net.n_factors, seconds=time.perf_counter() - t0,
                  diagnostics={"worlds": sum(c.n_worlds for c in dec.components),
                               "components": len(dec.components),
                               "largest_component_worlds": (dec.components[0].n_worlds
                                                            if dec.components else 1),
                               # log Z is only known when every component was enumerated
                               "log_z": float(log_z) if not skipped else None,
                               **({"skipped_components": skipped} if skipped else {})})


def _single_atom_components(net, comps):
    """P(atom = 1) and log Z of components whose only free variable is one binary atom.

    Every factor row of such a component reads no other unknown atom, so two worlds serve all
    of them at once: the evidence with every one of these atoms false, and with all true; the
    rows' truths are summed per component (``np.add.at``).
    """
    ids = np.array([int(c.binary[0]) for c in comps], dtype=np.int64)
    base = np.nan_to_num(net.evidence, nan=0.0)
    worlds = np.stack([base, base])
    worlds[0, ids], worlds[1, ids] = 0.0, 1.0
    lw = np.zeros((2, len(comps)))
    rows_by_skeleton: dict[tuple, list] = {}
    for k, comp in enumerate(comps):
        for b in comp.batches:
            rows_by_skeleton.setdefault((id(b.compiled), b.hard), []).append((b, k))
    for (_, hard), parts in rows_by_skeleton.items():
        compiled = parts[0][0].compiled
        atoms = np.concatenate([b.atoms for b, _ in parts])
        weights = np.concatenate([b.weights for b, _ in parts])
        owner = np.concatenate([np.full(b.n_rows, k, dtype=np.int64) for b, k in parts])
        for v in (0, 1):
            t = compiled.evaluate(worlds[v][atoms])
            if hard:
                lw[v, np.unique(owner[t < 1.0])] = -np.inf
            else:
                np.add.at(lw[v], owner, weights * t)
    p = net.prior[ids]
    has = ~np.isnan(p)
    with np.errstate(divide="ignore"):
        lw[1, has] += np.log(p[has])
        lw[0, has] += np.log1p(-p[has])
    log_z = np.logaddexp(lw[0], lw[1])
    if np.isneginf(log_z).any():
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    return np.exp(lw[1] - log_z), log_z


def enumeration_cost(comp) -> int:
    """Cells enumeration evaluates on ``comp``: worlds x the slots of all its rows."""
    return comp.n_worlds * max(1, sum(b.atoms.size for b in comp.batches))


def _component_marginals(net, comp, targets):
    atom_t = [t for t in targets if t.atom_id is not None]
    formula_t = [t for t in targets if t.atom_id is None]
    en = _Enumeration(net, comp, [t.atom_id for t in atom_t], [t.ids for t in formula_t])
    atom_cols = en.columns[[t.atom_id for t in atom_t]] if atom_t else np.zeros(0, np.int64)
    top, z = -np.inf, 0.0
    num_atoms = np.zeros(len(atom_t))
    num_formulas = np.zeros(len(formula_t))
    for w, lw in en.chunks():
        m = lw.max()
        if m == -np.inf:
            continue
        if m > top:
            scale = np.exp(top - m) if top > -np.inf else 0.0
            z, top = z * scale, m
            num_atoms *= scale
            num_formulas *= scale
        p = np.exp(lw - top)
        z += p.sum()
        if atom_t:
            num_atoms += np.einsum("i,ij->j", p, w[:, atom_cols])
        for k, t in enumerate(formula_t):
            num_formulas[k] += np.einsum("i,i->", p, t.value(w, en.columns))
    if z == 0.0:
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    it_a, it_f = iter(num_atoms), iter(num_formulas)
    num = np.array([next(it_a) if t.atom_id is not None else next(it_f) for t in targets])
    return z, top, num


def exact_map(net, *, queries=None, max_worlds=None) -> Result:
    """The most probable world, by enumeration (ties: the first world in enumeration order)."""
    t0 = time.perf_counter()
    targets, dec, _where, base = _prepare(net, queries, max_worlds)
    world = base.copy()
    total = 0.0
    for comp in dec.components:
        en = _Enumeration(net, comp)
        best, best_w = -np.inf, None
        for w, lw in en.chunks():
            i = int(np.argmax(lw))
            if lw[i] > best:
                best, best_w = float(lw[i]), w[i].copy()
        if best_w is None:
            raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
        world[en.cols] = best_w
        total += best
    world[dec.isolated] = (isolated_probability(net, dec) > 0.5).astype(float)
    values = {t.key: float(t.value(world[None, :])[0]) for t in targets}
    return Result(method="exact-map", marginals=values, map=values, world=world,
                  n_ground_atoms=net.n_atoms, n_ground_factors=net.n_factors,
                  seconds=time.perf_counter() - t0,
                  diagnostics={"worlds": sum(c.n_worlds for c in dec.components),
                               "components": len(dec.components), "log_weight": total})


__all__ = ["exact_marginals", "exact_map", "count_worlds", "describe_count", "check_weights",
           "DEFAULT_MAX_WORLDS", "MAX_WEIGHT_SUM"]
