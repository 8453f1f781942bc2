"""Context reduction: split a ground network into independent connected components.

Two unknown atoms are connected when a ground factor reads both, when they are in one mutex
block, or when one ground-formula query reads both. The distribution factorises over the
connected components, so exact inference enumerates each component on its own: the cost is the
*sum* of the components' world counts instead of their product. Unknown atoms that nothing reads
are *isolated* (their marginal is their soft-evidence prior, or 1/2); factor rows with no unknown
atom at all are *constant* (only a false hard one matters: it leaves no world).

Components are found by :func:`connected_labels` (union-find in numpy: hooking and pointer
jumping) on the edges built from the factor arrays (each row links its unknown atoms to its
first one). It replaced scipy's ``connected_components``, whose import (scipy.sparse, about
0.3-0.6 s) was most of the start-up time of ``mlnplan query``.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A", "B", "C")),),
...           formulas=(WeightedFormula(Atom("P", (Variable("x"),)), 1.0),))
>>> [c.n_worlds for c in decompose(ground(mln, None, queries=("P",))).components]
[2, 2, 2]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mlnplan.grounding.batches import Batch, batch_groups


@dataclass(frozen=True, eq=False)
class Component:
    """One connected component of the unknown atoms.

    Attributes
    ----------
    binary : ndarray of int
        Its unknown atoms outside mutex blocks.
    blocks : tuple of (ndarray of int, bool)
        Its open mutex blocks and whether each is exactly-one.
    batches : tuple of Batch
        The factor rows that read its atoms.
    prior : ndarray of int
        Its soft-evidence atoms.
    n_worlds : int
        ``2 ** len(binary)`` times the number of states of every block.
    """

    binary: np.ndarray = field(repr=False)
    blocks: tuple = field(repr=False)
    batches: tuple = field(repr=False)
    prior: np.ndarray = field(repr=False)
    n_worlds: int = 1


@dataclass(frozen=True, eq=False)
class Decomposition:
    """Components (largest first), isolated atoms, the component of every atom, constant rows."""

    components: tuple
    isolated: np.ndarray = field(repr=False)
    label: np.ndarray = field(repr=False)
    constant: tuple = field(repr=False)


def _rows(batch: Batch, rows: np.ndarray) -> Batch:
    return Batch(compiled=batch.compiled, atoms=batch.atoms[rows], weights=batch.weights[rows],
                 hard=batch.hard, group_index=batch.group_index[rows])


def connected_labels(n: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The connected components of the undirected graph on ``n`` nodes with edges
    ``src[k] -- dst[k]``: every node's label is the smallest node of its component.

    Each round hooks every root onto the smallest root it has an edge to, then jumps pointers
    until every node points at its root. A root with an edge to another component either
    hooks or is hooked onto, so the number of components that still have such edges at least
    halves per round: O(log n) rounds of vectorised work.

    Example
    -------
    >>> connected_labels(6, np.array([0, 4, 2]), np.array([3, 5, 3])).tolist()
    [0, 1, 0, 0, 4, 4]
    """
    src = np.asarray(src, dtype=np.int64)
    dst = np.asarray(dst, dtype=np.int64)
    if 0 < 8 * src.size < n:
        # few edges among many nodes (a query's context inside a large atom space): label the
        # nodes that have edges, renumbered in order, so the pointer jumps run over those only
        nodes, inverse = np.unique(np.concatenate([src, dst]), return_inverse=True)
        inner = connected_labels(nodes.shape[0], inverse[:src.size], inverse[src.size:])
        out = np.arange(n, dtype=np.int64)
        out[nodes] = nodes[inner]
        return out
    parent = np.arange(n, dtype=np.int64)
    while src.size:
        a, b = parent[src], parent[dst]
        differ = a != b
        if not differ.any():
            break
        a, b = a[differ], b[differ]
        src, dst = src[differ], dst[differ]
        np.minimum.at(parent, np.maximum(a, b), np.minimum(a, b))
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped
    return parent


def decompose(net, *, linked=()) -> Decomposition:
    """Split ``net`` into connected components (module docstring).

    Parameters
    ----------
    net : GroundNetwork
    linked : iterable of arrays of atom ids
        Atoms that must share a component (the atoms of each ground-formula query).
    """
    n = net.n_atoms
    unknown = np.isnan(net.evidence)
    batches = batch_groups(net.groups)
    src, dst = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    read = np.zeros(n, dtype=bool)
    anchors, constant = [], []
    for b in batches:
        u = unknown[b.atoms]
        has = u.any(axis=1)
        first = np.argmax(u, axis=1)
        anchor = np.where(has, b.atoms[np.arange(b.n_rows), first], -1)
        anchors.append(anchor)
        cells = u & has[:, None]
        src.append(np.broadcast_to(anchor[:, None], b.atoms.shape)[cells])
        dst.append(b.atoms[cells])
        read[b.atoms[cells]] = True
        if (~has).any():
            constant.append(_rows(b, np.flatnonzero(~has)))
    in_block = np.zeros(n, dtype=bool)
    for ids in net.blocks:
        in_block[ids] = True
        src.append(np.full(ids.shape[0], ids[0], dtype=np.int64))
        dst.append(ids.astype(np.int64))
    for ids in linked:
        ids = np.asarray(ids, dtype=np.int64)
        ids = ids[unknown[ids]]
        if ids.size:
            read[ids] = True
            src.append(np.full(ids.shape[0], ids[0], dtype=np.int64))
            dst.append(ids)
    s, d = np.concatenate(src), np.concatenate(dst)
    raw = connected_labels(n, s, d)
    nodes = unknown & (read | in_block)
    label = np.full(n, -1, dtype=np.int64)
    uniq, compact = np.unique(raw[nodes], return_inverse=True)
    label[nodes] = compact
    n_comp = uniq.shape[0]
    binary = _split(np.flatnonzero(nodes & ~in_block), label, n_comp)
    has_prior = np.flatnonzero(unknown & ~np.isnan(net.prior) & nodes)
    priors = _split(has_prior, label, n_comp)
    comp_blocks: list[list] = [[] for _ in range(n_comp)]
    for ids, ex in zip(net.blocks, net.exhaustive):
        comp_blocks[label[ids[0]]].append((ids, bool(ex)))
    comp_batches: list[list] = [[] for _ in range(n_comp)]
    for b, anchor in zip(batches, anchors):
        rows = np.flatnonzero(anchor >= 0)
        if rows.size == 0:
            continue
        lab = label[anchor[rows]]
        order = np.argsort(lab, kind="stable")
        lab_sorted = lab[order]
        cuts = np.flatnonzero(np.diff(lab_sorted)) + 1
        for part in np.split(order, cuts):
            comp_batches[int(lab[part[0]])].append(_rows(b, rows[part]))
    comps = []
    for c in range(n_comp):
        worlds = 2 ** int(binary[c].shape[0])
        for ids, ex in comp_blocks[c]:
            worlds *= ids.shape[0] + (0 if ex else 1)
        comps.append(Component(binary=binary[c], blocks=tuple(comp_blocks[c]),
                               batches=tuple(comp_batches[c]), prior=priors[c], n_worlds=worlds))
    order = sorted(range(n_comp), key=lambda c: -comps[c].n_worlds)
    relabel = np.empty(max(n_comp, 1), dtype=np.int64)
    relabel[order] = np.arange(n_comp)
    label[nodes] = relabel[label[nodes]]
    isolated = np.flatnonzero(unknown & ~read & ~in_block)
    return Decomposition(components=tuple(comps[c] for c in order), isolated=isolated,
                         label=label, constant=tuple(constant))


def isolated_probability(net, dec: Decomposition) -> np.ndarray:
    """P(atom = 1) of each of ``dec.isolated`` (atoms no factor reads): its soft-evidence
    prior, or 1/2. MAP methods report such an atom at its more probable value, 0 on a tie."""
    p = net.prior[dec.isolated]
    return np.where(np.isnan(p), 0.5, p)


def _split(ids: np.ndarray, label: np.ndarray, n_comp: int) -> list[np.ndarray]:
    out = [np.zeros(0, dtype=np.int64) for _ in range(n_comp)]
    if ids.size == 0:
        return out
    lab = label[ids]
    order = np.argsort(lab, kind="stable")
    cuts = np.flatnonzero(np.diff(lab[order])) + 1
    for part in np.split(ids[order], cuts):
        out[int(label[part[0]])] = part
    return out


__all__ = ["Component", "Decomposition", "decompose"]
