"""Cluster moves (Swendsen–Wang through MC-SAT's slice): flipping many atoms at once.

Single-variable moves cannot leave a strong ferromagnet: with ``3 P(x) <=> P(y)`` over six
constants, every world but all-true and all-false is about ``exp(-30)`` less likely than those
two, so a chain started in one of them stays there (both samplers gave 0 or 1 where the answer
is 1/2). Swendsen and Wang's move for the Ising model is the cure, and MC-SAT's slice is its
generalisation to any weighted formulas (Poon & Domingos 2006 make the link): given the current
world, every soft ground formula that is satisfied in the direction of its weight ``w`` is
*selected* with probability ``1 - exp(-|w|)``, every hard one always; any move that keeps the
uniform distribution on the worlds satisfying every selected formula then leaves the model's
distribution invariant.

The move here, given a selection (:meth:`~mlnplan.inference.chains.Chains.select`):

1. the free binary atoms (unknown, outside mutex blocks) of every selected row are joined into
   clusters (connected components, found for all chains at once by label propagation with
   pointer jumping);
2. every cluster is proposed to flip (all its atoms negated) with probability 1/2;
3. a proposal is kept unless it makes a selected row false in the direction of its weight.

Flipping a cluster is its own inverse and is proposed with the same probability from either
side, so accepting exactly the flips that stay in the slice is a Metropolis move for the
uniform distribution on it. Every selected row's free binary atoms lie in one cluster, so the
clusters are accepted independently. Rows that a flip of all their free atoms leaves unchanged
(``P(x) <=> P(y)``; ``Friends(x,y) => (Smokes(x) <=> Smokes(y))`` with ``Friends`` known) are
never the reason for a rejection: a ferromagnet of such rows flips as a whole, as in
Swendsen–Wang. Couplings whose rows are not each symmetric under the flip (``3 P(x) ^ P(y)``
with ``3 !P(x) ^ !P(y)``) reject most of these flips.

The move is made only when the network has a soft row that couples two or more free binary
atoms symmetrically (:attr:`ClusterMove.useful`); otherwise it could not help and costs a pass.

*Whole-component flips* (:meth:`ClusterMove.flip`) cover the case where the model as a whole
is symmetric but no single row is: ``3 P(x) ^ P(y)`` with ``3 !P(x) ^ !P(y)`` (each formula is
the other one negated). A connected component of free binary atoms whose log-weight does not
change when all of its atoms are negated (checked on probe worlds when the sampler is built)
is proposed to flip with probability 1/2 and kept by the Metropolis rule (always, when the
symmetry is exact; a hard row made false rejects it). Components where the test fails, for
example with a field ``0.5 P(A)`` added, do not get the move; those chains still freeze, and
the diagnostic flags the run as not mixed (``mixed: False``).

Example
-------
>>> from mlnplan.api import parse_mln
>>> from mlnplan.grounding import ground
>>> from mlnplan.inference.chains import Chains
>>> net = ground(parse_mln("t = {A, B, C}\\nP(t)\\n3 P(x) <=> P(y)\\n"), None, queries=("P",))
>>> c = Chains(net, chains=4, rng=0)
>>> move = ClusterMove(c)
>>> move.useful
True
>>> ClusterMove(Chains(ground(parse_mln("t = {A, B}\\nP(t)\\n3 P(x) ^ P(y)\\n"), None,
...                            queries=("P",)))).useful      # not symmetric under the flip
False
"""

from __future__ import annotations

import numpy as np


def components(u: np.ndarray, v: np.ndarray, n: int) -> np.ndarray:
    """Connected components of the graph on ``n`` nodes with edges ``u[i] - v[i]``: each node's
    label is the smallest node of its component.

    Example
    -------
    >>> components(np.array([0, 3]), np.array([2, 4]), 5).tolist()
    [0, 1, 0, 3, 3]
    """
    lab = np.arange(n, dtype=np.int64)
    if u.size == 0:
        return lab
    while True:
        m = np.minimum(lab[u], lab[v])
        new = lab.copy()
        np.minimum.at(new, u, m)
        np.minimum.at(new, v, m)
        while True:  # pointer jumping: every node points at its label's label
            nxt = new[new]
            if np.array_equal(nxt, new):
                break
            new = nxt
        if np.array_equal(new, lab):
            return lab
        lab = new


class ClusterMove:
    """The cluster move of the module docstring on a :class:`~mlnplan.inference.chains.Chains`.

    Calling it with a selection ((n_chains, n_rows) bool, every hard row included) flips the
    accepted clusters of every chain in place (worlds and row codes) and returns how many atoms
    it flipped over all chains.
    """

    def __init__(self, chains):
        self.chains = chains
        net = chains.net
        free = np.isnan(net.evidence)
        for ids in net.blocks:
            free[np.asarray(ids, dtype=np.int64)] = False
        index = np.full(net.n_atoms + 1, -1, dtype=np.int64)
        self.atoms = np.flatnonzero(free)
        n = self.atoms.shape[0]
        index[self.atoms] = np.arange(n)
        self.n = n
        evidence = np.nan_to_num(net.evidence, nan=0.0).astype(np.int64)
        rows, slots, shifts, edge_rows, edge_a, edge_b = [], [], [], [], [], []
        useful = False
        width = max([t.n_slots for t in chains.tables] + [1])
        for k, t in enumerate(chains.tables):
            fi = index[t.atoms]                                   # (n_rows, S), -1 if not free
            has = (fi >= 0).sum(axis=1)
            mine = np.flatnonzero(has >= 1)
            if mine.size == 0:
                continue
            g = chains.first[k] + mine
            f = fi[mine]
            rows.append(g)
            pad = np.full((mine.shape[0], width), n, dtype=np.int64)  # n: a column of zeros
            pad[:, :t.n_slots] = np.where(f >= 0, f, n)
            slots.append(pad)
            sh = np.zeros((mine.shape[0], width), dtype=np.int64)
            sh[:, :t.n_slots] = np.arange(t.n_slots)
            shifts.append(sh)
            # edges: each row's free atoms chained (first - second, first - third, ...)
            first = np.where(f >= 0, f, n).min(axis=1)
            for s in range(t.n_slots):
                on = (f[:, s] >= 0) & (f[:, s] != first)
                edge_rows.append(g[on])
                edge_a.append(first[on])
                edge_b.append(f[on, s])
            if not t.hard and not useful:
                useful = _symmetric_coupling(t, mine, f, evidence)
        cat = (lambda parts, shape=(0,): np.concatenate(parts) if parts else
               np.zeros(shape, dtype=np.int64))
        self.rows = cat(rows)
        self.slots = cat(slots, (0, width))
        self.shifts = cat(shifts, (0, width))
        self.first_free = np.where(self.slots < n, self.slots, n).min(axis=1) if \
            self.rows.size else np.zeros(0, dtype=np.int64)
        self.edge_rows, self.edge_a, self.edge_b = cat(edge_rows), cat(edge_a), cat(edge_b)
        self.useful = bool(useful and self.edge_rows.size)
        self.offset = chains.offset[self.rows].astype(np.int64)
        self.moves = 0      # calls that could flip something
        self.flipped = 0    # atoms flipped, over all chains
        self._symmetric_components()

    def _xor(self, flip: np.ndarray, which=slice(None)) -> np.ndarray:
        """(n_chains, n_rows_with_free_atoms) code masks of the atoms ``flip`` ((C, n) bool);
        ``which``: only those rows (indices into :attr:`rows`)."""
        ext = np.concatenate([flip, np.zeros((flip.shape[0], 1), dtype=bool)], axis=1)
        return (ext[:, self.slots[which]].astype(np.int32) << self.shifts[which]).sum(
            axis=2).astype(np.int32)

    # ------------------------------------------------------------- whole-component flips

    def _symmetric_components(self) -> None:
        """Find the connected components (through every row, selected or not) of two or more
        free binary atoms whose log-weight does not change when all their atoms are negated:
        ``3 P(x) ^ P(y)`` with ``3 !P(x) ^ !P(y)``, which the slice's clusters cannot flip (a
        selected row ``P(A) ^ P(B)`` is false after the flip). The test evaluates the flip on
        the chains' start worlds and on a few random worlds drawn from a generator of its own
        (the chains' random stream is not touched); it only decides whether :meth:`flip` is
        worth making, never what it does."""
        c, n = self.chains, self.n
        self.flip_useful = False
        self.flip_moves = 0
        self.component_flips = 0
        if n < 2 or self.edge_rows.size == 0:   # no row reads two free atoms
            return
        lab = components(self.edge_a, self.edge_b, n)
        sizes = np.bincount(lab, minlength=n)
        row_lab = lab[self.first_free]
        probe_rng = np.random.default_rng(0x5EED)
        worlds = np.concatenate([c.x[:, self.atoms].astype(bool),
                                 probe_rng.random((4, n)) < 0.5])
        codes = self._probe_codes(worlds)
        flip = np.ones_like(worlds)
        after = codes ^ self._xor(flip)
        t0, t1 = c.truth[codes + self.offset], c.truth[after + self.offset]
        hard = c.hard[self.rows]
        w = np.where(hard, 0.0, c.weight[self.rows])
        d = np.zeros((worlds.shape[0], n))
        np.add.at(d.T, row_lab, ((t1 - t0) * w).T)
        scale = np.zeros(n)
        np.add.at(scale, row_lab, np.abs(w))
        changed = np.zeros((worlds.shape[0], n), dtype=bool)
        np.logical_or.at(changed.T, row_lab, (hard & (t0 != t1)).T)
        ok = (np.abs(d) <= 1e-9 * np.maximum(scale, 1.0)).all(axis=0) & ~changed.any(axis=0)
        roots = np.flatnonzero(ok & (sizes >= 2) & (lab == np.arange(n)))
        if roots.size == 0:
            return
        index = np.full(n, -1, dtype=np.int64)
        index[roots] = np.arange(roots.shape[0])
        self.flip_atom_k = index[lab]                                  # (n,) component or -1
        self.flip_which = np.flatnonzero(index[row_lab] >= 0)          # rows of those components
        self.flip_row_k = index[row_lab[self.flip_which]]
        self.flip_k = roots.shape[0]
        self.flip_useful = True

    def _probe_codes(self, worlds: np.ndarray) -> np.ndarray:
        """Row codes (of :attr:`rows`) in worlds that set the free atoms to ``worlds`` (W, n)
        and every other atom as in chain 0."""
        c = self.chains
        base = c.codes[0, self.rows] & ~self._xor(
            c.x[:1, self.atoms].astype(bool))[0]                        # free bits cleared
        return base[None, :] | self._xor(worlds)

    def flip(self) -> int:
        """A Metropolis move on the model's distribution: every component found by
        :meth:`_symmetric_components` is proposed to flip (all its atoms negated) with
        probability 1/2 in every chain and kept with probability ``min(1, exp(delta))``,
        ``delta`` the change of its log-weight (0 for an exactly symmetric component), unless
        it makes a hard row false. Components share no row, so they are decided independently.
        Returns the atoms flipped over all chains."""
        if not self.flip_useful:
            return 0
        c, n, K = self.chains, self.n, self.flip_k
        C = c.n_chains
        propose = c.rng.random((C, K)) < 0.5
        on = self.flip_atom_k >= 0
        flip = np.zeros((C, n), dtype=bool)
        flip[:, on] = propose[:, self.flip_atom_k[on]]
        which = self.flip_which
        rows = self.rows[which]
        codes = c.codes[:, rows]
        xor = self._xor(flip, which)
        off = self.offset[which]
        t0, t1 = c.truth[codes + off], c.truth[(codes ^ xor) + off]
        hard = c.hard[rows]
        d = np.zeros((C, K))
        np.add.at(d.T, self.flip_row_k, ((t1 - t0) * np.where(hard, 0.0, c.weight[rows])).T)
        bad = np.zeros((C, K), dtype=bool)
        np.logical_or.at(bad.T, self.flip_row_k, (hard & (t1 == 0)).T)
        accept = propose & ~bad & (c.rng.random((C, K)) < np.exp(np.minimum(d, 0.0)))
        self.flip_moves += 1
        if not accept.any():
            return 0
        flip[:, on] = accept[:, self.flip_atom_k[on]]
        c.codes[:, rows] = codes ^ self._xor(flip, which)
        c.x[:, self.atoms] ^= flip.astype(np.int8)
        done = int(flip.sum())
        self.component_flips += done
        return done

    def __call__(self, selected: np.ndarray) -> int:
        c = self.chains
        n_chains, n = c.n_chains, self.n
        if not self.useful or n == 0:
            return 0
        on = selected[:, self.edge_rows]                                # (C, n_edges)
        ci, ei = np.nonzero(on)
        if ci.size == 0:
            return 0
        lab = components(ci * n + self.edge_a[ei], ci * n + self.edge_b[ei], n_chains * n)
        propose = (c.rng.random(n_chains * n) < 0.5)[lab]              # a coin per cluster
        flip = propose.reshape(n_chains, n)
        codes = c.codes[:, self.rows]
        after = c.truth[(codes ^ self._xor(flip)) + self.offset]
        want = np.where(c.hard[self.rows], 1, c.weight[self.rows] > 0)
        bad = selected[:, self.rows] & (after != want)
        reject = np.zeros(n_chains * n + 1, dtype=bool)
        bc, br = np.nonzero(bad)
        reject[lab[bc * n + self.first_free[br]]] = True
        flip = (propose & ~reject[lab]).reshape(n_chains, n)
        self.moves += 1
        if not flip.any():
            return 0
        c.codes[:, self.rows] = codes ^ self._xor(flip)
        c.x[:, self.atoms] ^= flip.astype(np.int8)
        done = int(flip.sum())
        self.flipped += done
        return done

    def diagnostics(self) -> dict:
        """``cluster_flips``: atoms flipped by cluster moves per chain and step."""
        out = {}
        if self.useful:
            out["cluster_flips"] = self.flipped / (max(self.moves, 1) * self.chains.n_chains)
        if self.flip_useful:
            out["component_flips"] = self.component_flips / (
                max(self.flip_moves, 1) * self.chains.n_chains)
        return out


def _symmetric_coupling(table, mine, free_index, evidence) -> bool:
    """Whether some row of ``table`` (soft) reads two or more free atoms and keeps its truth when
    all of them are negated, whatever its other atoms (blocks vary; evidence is fixed)."""
    two = (free_index >= 0).sum(axis=1) >= 2
    if not two.any():
        return False
    S = table.n_slots
    pow2 = 1 << np.arange(S, dtype=np.int64)
    free = free_index[two] >= 0
    masks = (free * pow2).sum(axis=1)
    # the other slots: evidence (fixed), or block atoms (taken at 0 here: this only decides
    # whether the move is worth making, never what it does)
    values = (evidence[table.atoms[mine[two]]] * pow2).sum(axis=1) & ~masks
    codes = np.arange(1 << S, dtype=np.int64)
    truth = table.truth
    for mask, value in np.unique(np.stack([masks, values], axis=1), axis=0).tolist():
        agree = (codes & ~mask) == value
        if (truth[codes[agree]] == truth[codes[agree] ^ mask]).all():
            return True
    return False


__all__ = ["ClusterMove", "components"]
