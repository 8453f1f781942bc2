"""The grounder's evidence join: which variable bindings of a formula the evidence leaves open.

Every literal ``L`` of a formula whose value alone can decide the formula (a conjunct of a
conjunction, a disjunct of a disjunction, an antecedent atom of an implication: :func:`guards`)
restricts the formula's variables to the tuples where ``L``'s atom is *not* at that deciding
value. Such a relation is read from the sparse evidence relations of the atom's predicate
(:mod:`mlnplan.grounding.sparse`), never from its dense N² tensor:

* when the atom's default class is excluded (``Friends(x, y)`` of a closed ``Friends``, whose
  false atoms decide ``Friends(x, y) => ...``), the allowed tuples are listed: a *positive*
  relation, as many rows as the evidence has true or unknown atoms;
* otherwise the excluded tuples are listed (``Knows(x, z)`` of an open ``Knows``, excluded where
  it is known true): a *negative* relation, applied as an anti-join (a membership test of the
  rows' keys in its sorted keys) once its variables are bound; listed as rows only when its
  variables span at most :data:`DENSE_LIMIT` tuples.

The positive relations are joined (sort + ``searchsorted``), cheapest first and those sharing
variables with the rows so far first; a relation whose variables are all bound filters the rows
instead; negative relations left over filter every chunk of bindings once the variables no
relation binds are crossed with their domains (:func:`binding_chunks`). The join only prunes: the
grounder still drops every grounding the evidence decides, so a relation left out never changes
the network, only the work.

Example
-------
>>> from mlnplan.logic import Atom, And, Not, Variable
>>> x = Variable("x")
>>> sorted((str(a), v, r) for a, v, r in guards(And((Atom("S", (x,)), Not(Atom("C", (x,)))))))
[('C(x)', 1.0, 0.0), ('S(x)', 0.0, 0.0)]
"""

from __future__ import annotations

import math

import numpy as np

from mlnplan.grounding.limits import check_groundings
from mlnplan.grounding.sparse import CLASSES, FALSE, TRUE, UNKNOWN, EvidenceIndex, class_of
from mlnplan.logic.formulas import And, Atom, Formula, Implies, Not, Or
from mlnplan.logic.terms import Constant, Variable

#: A negative relation is listed as rows only over at most this many variable tuples.
DENSE_LIMIT = 1 << 22
_TABLE_LIMIT = 1 << 25  # membership by a boolean table (32 MiB at most) rather than a search


def cross(variables, sizes) -> np.ndarray:
    """Every tuple over the domains of ``variables`` (rows in ``variables`` order)."""
    if not variables:
        return np.zeros((1, 0), dtype=np.int64)
    shape = tuple(sizes[v] for v in variables)
    if 0 in shape:
        return np.zeros((0, len(variables)), dtype=np.int64)
    return np.indices(shape).reshape(len(shape), -1).T.astype(np.int64)


def guards(f: Formula) -> set[tuple[Atom, float, float]]:
    """``(atom, v, r)``: if ``atom`` has the value ``v`` (0 or 1), ``f`` has the value ``r``."""
    match f:
        case Atom():
            return {(f, 1.0, 1.0), (f, 0.0, 0.0)}
        case Not(c):
            return {(a, v, 1.0 - r) for a, v, r in guards(c)}
        case And(ops):
            return {(a, v, r) for o in ops for a, v, r in guards(o) if r == 0.0}
        case Or(ops):
            return {(a, v, r) for o in ops for a, v, r in guards(o) if r == 1.0}
        case Implies(a, c):
            return guards(Or((Not(a), c)))
        case _:
            return set()


def deciding_atoms(f, hard) -> dict:
    """``{atom: deciding values}`` of the literals of ``f`` that alone can decide it."""
    deciding: dict[Atom, set[float]] = {}
    for atom, v, r in guards(f):
        # a hard grounding the evidence makes false must reach the violation check
        if hard and r != 1.0:
            continue
        if any(isinstance(t, Variable) for t in atom.args):
            deciding.setdefault(atom, set()).add(v)
    return deciding


def _member(query: np.ndarray, keys: np.ndarray, full: int) -> np.ndarray:
    """``query[i] in keys`` (``keys`` sorted, distinct, in ``[0, full)``)."""
    if keys.shape[0] == 0 or query.shape[0] == 0:
        return np.zeros(query.shape[0], dtype=bool)
    if full <= _TABLE_LIMIT and full <= 16 * query.shape[0]:
        table = np.zeros(full, dtype=bool)
        table[keys] = True
        return table[query]
    pos = np.searchsorted(keys, query)
    pos[pos == keys.shape[0]] = 0
    return keys[pos] == query


class Literal:
    """The relation of one atom of a formula: the tuples of its distinct variables whose atom is
    in one of the evidence classes ``allowed`` (:mod:`mlnplan.grounding.sparse`), kept as sorted
    keys (``ravel_multi_index`` over the variables' domains) of the allowed tuples (``positive``)
    or of the others.

    Attributes
    ----------
    vars : list of str
        The atom's distinct variables, in order of first appearance.
    full : int
        Tuples over their domains.
    count : int
        Allowed tuples.
    """

    def __init__(self, atom: Atom, allowed, layout, index: EvidenceIndex, sizes):
        pe = index[atom.predicate]
        self.atom = atom
        self.vars = list(dict.fromkeys(t.name for t in atom.args if isinstance(t, Variable)))
        self.dims = tuple(int(sizes[v]) for v in self.vars)
        self.full = math.prod(self.dims)
        self.positive = pe.default not in allowed
        listed = [c for c in CLASSES
                  if c != pe.default and (c in allowed) == self.positive]
        parts = [self._keys(pe.ids(c), pe.shape, layout) for c in listed]
        parts = [p for p in parts if p.shape[0]]
        if not parts:
            self.keys = np.zeros(0, dtype=np.int64)
        elif len(parts) == 1:
            self.keys = parts[0]
        else:
            self.keys = np.sort(np.concatenate(parts))
        n = int(self.keys.shape[0])
        self.count = n if self.positive else self.full - n
        # the classes the allowed tuples' atoms can be in (the predicate's, not the sub-block's:
        # a superset, so one class here means one value for every allowed tuple)
        self.classes = frozenset(c for c in allowed if pe.count(c) > 0)

    @property
    def value(self) -> float | None:
        """The evidence value every allowed tuple's atom has (1, 0 or ``nan``), if there is
        one."""
        return _value_of(self.classes)

    def _keys(self, local: np.ndarray, shape, layout) -> np.ndarray:
        """Keys of the tuples of the atoms ``local`` (local ids of the predicate) that match the
        atom's constants and repeated variables; sorted, as ``local`` is."""
        if local.shape[0] == 0:
            return np.zeros(0, dtype=np.int64)
        pred = layout.mln.predicate(self.atom.predicate)
        coords = np.unravel_index(local, shape)
        keep = None
        first: dict[str, int] = {}
        for k, t in enumerate(self.atom.args):
            if isinstance(t, Constant):
                m = coords[k] == layout.constant_index[pred.types[k]][t.name]
            elif t.name in first:
                m = coords[k] == coords[first[t.name]]
            else:
                first[t.name] = k
                continue
            keep = m if keep is None else keep & m
        cols = [coords[first[v]] if keep is None else coords[first[v]][keep] for v in self.vars]
        return np.ravel_multi_index(tuple(cols), self.dims).astype(np.int64)

    @property
    def listable(self) -> bool:
        """Whether :meth:`rows` lists the allowed tuples (a negative relation over more than
        :data:`DENSE_LIMIT` tuples is only ever a filter)."""
        return self.positive or self.full <= DENSE_LIMIT

    def rows(self) -> np.ndarray:
        """The allowed tuples, (count, len(vars)) int64, in key order."""
        if self.positive:
            keys = self.keys
        else:
            allowed = np.ones(self.full, dtype=bool)
            allowed[self.keys] = False
            keys = np.flatnonzero(allowed)
        if not self.vars:
            return np.zeros((keys.shape[0], 0), dtype=np.int64)
        return np.stack(np.unravel_index(keys, self.dims), axis=1).astype(np.int64)

    def mask(self, cur_vars, cur) -> np.ndarray:
        """Which rows of ``cur`` (over ``cur_vars``, a superset of this literal's variables) are
        allowed: a membership test of their keys, no join."""
        q = np.ravel_multi_index(tuple(cur[:, cur_vars.index(v)] for v in self.vars), self.dims)
        member = _member(q, self.keys, self.full)
        return member if self.positive else ~member


def _value_of(classes) -> float | None:
    if len(classes) != 1:
        return None
    return {TRUE: 1.0, FALSE: 0.0, UNKNOWN: np.nan}.get(next(iter(classes)))


def deciding_literals(f, sizes, layout, index, *, hard=False, known=None):
    """The :class:`Literal` of every deciding atom of ``f`` that prunes something; ``None`` if
    one of them allows nothing (every grounding is decided). ``known`` (a dict), if given,
    receives ``{atom: value}`` for the atoms whose evidence value is the same on every tuple the
    literals allow (:attr:`Literal.value`)."""
    out = []
    for atom, values in deciding_atoms(f, hard).items():
        allowed = frozenset(CLASSES) - {class_of(v) for v in values}
        lit = Literal(atom, allowed, layout, index, sizes)
        if lit.count == 0:
            return None
        if known is not None and lit.value is not None:
            known[atom] = lit.value
        if lit.count < lit.full:
            out.append(lit)
    return out


def known_values(f, index, deciding: dict) -> dict:
    """``{atom: value}`` for every atom of ``f`` with variables whose evidence value is the same
    on every binding the join keeps: ``deciding`` (from :func:`deciding_literals`) and the atoms
    of predicates whose atoms all have one value (a predicate without evidence: ``nan``)."""
    out = dict(deciding)
    for atom in f.atoms():
        if atom in out or not any(isinstance(t, Variable) for t in atom.args):
            continue
        pe = index[atom.predicate]
        v = _value_of(frozenset(c for c in CLASSES if pe.count(c) > 0))
        if v is not None:
            out[atom] = v
    return out


def deciding_relations(f, variables, types, sizes, layout, evidence, *, hard=False, index=None):
    """The relations ``(variables, rows)`` of the literals of ``f`` that alone can decide it: the
    tuples where that literal is not at its deciding value. ``None`` if one of them is empty
    (every grounding is decided); relations that prune nothing, and negative ones too large to
    list (module docstring), are left out."""
    if any(sizes[v] == 0 for v in variables):
        return None
    index = EvidenceIndex(layout, evidence) if index is None else index
    lits = deciding_literals(f, sizes, layout, index, hard=hard)
    if lits is None:
        return None
    return [(list(lit.vars), lit.rows()) for lit in lits if lit.listable]


def join(f, variables, types, sizes, layout, evidence, *, hard=False, max_rows=None, what="",
         index=None):
    """``(joined variables, joined rows, the other variables, filters, known)``, or None if
    nothing survives; ``filters`` are the negative literals still to apply to every chunk of
    bindings (:func:`binding_chunks`), ``known`` the atoms whose evidence value is the same on
    every binding (:func:`known_values`: the grounder need not look them up)."""
    if any(sizes[v] == 0 for v in variables):
        return None
    index = EvidenceIndex(layout, evidence) if index is None else index
    known: dict = {}
    pending = deciding_literals(f, sizes, layout, index, hard=hard, known=known)
    if pending is None:
        return None
    known = known_values(f, index, known)
    pending.sort(key=lambda lit: lit.count)
    cur_vars, cur = [], np.zeros((1, 0), dtype=np.int64)
    filters: list[Literal] = []
    while pending:
        bound = set(cur_vars)
        for lit in [lit for lit in pending if set(lit.vars) <= bound]:
            pending.remove(lit)
            cur = np.compress(lit.mask(cur_vars, cur), cur, axis=0)  # faster than cur[mask]
        if cur.shape[0] == 0:
            return None
        listable = [lit for lit in pending if lit.listable]
        if not listable:
            filters = pending
            break
        lit = next((lit for lit in listable if set(lit.vars) & bound), listable[0])
        pending.remove(lit)
        rows = lit.rows()
        if not cur_vars:
            cur_vars, cur = list(lit.vars), rows
        else:
            cur_vars, cur = natural_join(cur_vars, cur, lit.vars, rows, sizes, max_rows=max_rows,
                                         what=what)
        if cur.shape[0] == 0:
            return None
    return cur_vars, cur, [v for v in variables if v not in cur_vars], filters, known


def binding_chunks(variables, joined, sizes, max_rows: int = 1 << 20, filters=()):
    """The bindings (rows in ``variables`` order): joined rows crossed with the other variables'
    domains, at most ``max_rows`` at a time so memory stays bounded, each chunk filtered by
    ``filters`` (literals over ``variables``)."""
    if joined is None:
        return
    cur_vars, cur, rest = joined
    order = [(cur_vars + rest).index(v) for v in variables]
    rest_shape = tuple(sizes[v] for v in rest)
    n_rest = int(np.prod(rest_shape, dtype=np.int64))
    total = cur.shape[0] * n_rest
    identity = order == list(range(len(order)))
    if not rest:
        # no crossing: the rows exist already, and chunks would only be copied together again
        rows = cur if identity else cur[:, order]
        for lit in filters:
            rows = np.compress(lit.mask(variables, rows), rows, axis=0)
        if rows.shape[0]:
            yield rows
        return
    for start in range(0, total, max_rows):
        k = np.arange(start, min(start + max_rows, total), dtype=np.int64)
        right = np.stack(np.unravel_index(k % n_rest, rest_shape), axis=1).astype(np.int64)
        rows = np.concatenate([cur[k // n_rest], right], axis=1)[:, order]
        for lit in filters:
            rows = np.compress(lit.mask(variables, rows), rows, axis=0)
        if rows.shape[0]:
            yield rows


def _dense_relation(atom, values, types, sizes, layout, evidence, *, equal_to=None):
    """:func:`relation` from the dense evidence tensor (for relations too large to list
    sparsely)."""
    start, stop = layout.span(atom.predicate)
    tensor = evidence[start:stop].reshape(layout.shapes[atom.predicate])
    index = []
    var_axes: dict[str, list[int]] = {}
    for k, t in enumerate(atom.args):
        if isinstance(t, Constant):
            pred_type = layout.mln.predicate(atom.predicate).types[k]
            index.append(layout.constant_index[pred_type][t.name])
        else:
            index.append(slice(None))
            var_axes.setdefault(t.name, []).append(k)
    sub = tensor[tuple(index)]
    allowed = (sub == equal_to) if equal_to is not None else ~np.isin(sub, list(values))
    coords = np.nonzero(allowed)
    positions = [k for k, t in enumerate(atom.args) if not isinstance(t, Constant)]
    cols = dict(zip(positions, coords))
    mask = np.ones(coords[0].shape[0] if coords else 0, dtype=bool)
    out_cols = []
    for v in var_axes:
        axes = var_axes[v]
        for extra in axes[1:]:
            mask &= cols[axes[0]] == cols[extra]
        out_cols.append(cols[axes[0]])
    rel = np.stack(out_cols, axis=1)[mask] if out_cols else np.zeros((0, 0), dtype=np.int64)
    return list(var_axes), rel.astype(np.int64)


def relation(atom, values, types, sizes, layout, evidence, *, equal_to=None, index=None):
    """Variable tuples for which ``atom`` is not at a deciding value in ``values`` (with
    ``equal_to``: for which it is exactly at that value), or None if that is every tuple."""
    index = EvidenceIndex(layout, evidence) if index is None else index
    if equal_to is not None:
        allowed = frozenset({class_of(equal_to)})
    else:
        allowed = frozenset(CLASSES) - {class_of(v) for v in values}
    lit = Literal(atom, allowed, layout, index, sizes)
    if lit.count >= lit.full:
        return None
    if lit.listable:
        return list(lit.vars), lit.rows()
    return _dense_relation(atom, values, types, sizes, layout, evidence, equal_to=equal_to)


def natural_join(va, a, vb, b, sizes, *, max_rows=None, what=""):
    """Rows of ``a`` (over ``va``) joined with rows of ``b`` (over ``vb``) on their shared
    variables, by sort + ``searchsorted``; the count is checked against ``max_rows`` before the
    result is allocated."""
    shared = [v for v in va if v in vb]
    extra = [v for v in vb if v not in shared]
    extra_idx = [vb.index(v) for v in extra]
    if not shared:
        check_groundings(a.shape[0] * b.shape[0], max_groundings=max_rows,
                         what=f"{what}, joining {', '.join(va)} with {', '.join(vb)}")
        ra = np.repeat(np.arange(a.shape[0]), b.shape[0])
        rb = np.tile(np.arange(b.shape[0]), a.shape[0])
    else:
        dims = tuple(sizes[v] for v in shared)
        ka = np.ravel_multi_index(tuple(a[:, va.index(v)] for v in shared), dims)
        kb = np.ravel_multi_index(tuple(b[:, vb.index(v)] for v in shared), dims)
        # relations listed from the evidence come sorted by their keys: no sort needed then
        presorted = bool(np.all(kb[1:] >= kb[:-1]))
        order = None if presorted else np.argsort(kb, kind="stable")
        kb_sorted = kb if presorted else kb[order]
        left = np.searchsorted(kb_sorted, ka, side="left")
        right = np.searchsorted(kb_sorted, ka, side="right")
        counts = right - left
        total = int(counts.sum())
        check_groundings(total, max_groundings=max_rows,
                         what=f"{what}, joining {', '.join(va)} with {', '.join(vb)}")
        ra = np.repeat(np.arange(a.shape[0]), counts)
        # the k-th match of row i is b's sorted row left[i] + k
        rb = np.arange(total, dtype=np.int64)
        rb += np.repeat(left - (np.cumsum(counts) - counts), counts)
        if order is not None:
            rb = order[rb]
    joined = np.empty((ra.shape[0], a.shape[1] + len(extra_idx)), dtype=np.int64)
    for j in range(a.shape[1]):
        joined[:, j] = a[:, j][ra]
    for j, c in enumerate(extra_idx):
        joined[:, a.shape[1] + j] = b[:, c][rb]
    return list(va) + extra, joined


__all__ = ["Literal", "DENSE_LIMIT", "cross", "guards", "deciding_atoms", "deciding_literals",
           "deciding_relations", "known_values", "join", "binding_chunks", "relation", "natural_join"]
