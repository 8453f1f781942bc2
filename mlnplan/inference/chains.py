"""Vectorised Markov chains over a ground network: the engine of Gibbs and MC-SAT.

*Variables.* A sampler moves *variables*, each a few atoms with a list of allowed joint states
(``states``, (n_states, k) of 0/1): an unknown binary atom (states 0, 1), an open mutex block of
``m`` atoms (``m`` one-hot states, plus all-false for an at-most-one block), and — so that hard
formulas do not freeze the chain — the free binary atoms of every hard (or strongly weighted)
ground formula with 2 to :data:`ROW_BLOCK_MAX` of them, moved jointly over all ``2 ** k`` states
(the noisy-or of pracmln's alarm model, ``alarm(x) <=> cause1(x) v cause2(x)``, cannot change
``alarm`` one atom at a time).

*Colours.* Two variables conflict when one ground factor reads atoms of both (or they share an
atom). A greedy colouring of that graph splits the variables into classes that share no factor,
so a whole class is updated at once, exactly as one after the other; a sweep updates every
class in turn.

*Updates.* Every factor row keeps its code (:mod:`mlnplan.inference.tables`) in every chain,
an int array (n_chains, n_rows) per table. For a class, the codes of the rows its variables
touch are read once, the variables' bits cleared, and each joint state's bits or-ed in: one
table lookup gives the truth of every touched row in every state, (n_chains, n_states, n_rows).
Weighted and summed per variable (``np.add.reduceat``) these give the conditional log-weights
(Gibbs); hard rows, and in MC-SAT's slice step the selected rows, that a state would make false
exclude it. A state is then drawn per variable and chain, and the codes are updated in place.
The conditional probabilities of binary atoms and blocks are kept as Rao-Blackwellised
estimates (``rb``), which have far less variance than counting sampled values.

Chains start from a world that satisfies the hard formulas (MaxWalkSAT on the hard formulas,
a different random start per chain) and never leave the feasible set. The start also satisfies,
as far as MaxWalkSAT can, the near-deterministic soft formulas (:data:`NEAR_HARD_WEIGHT`), which
the chains may leave.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A", "B")),),
...           formulas=(WeightedFormula(Atom("P", (Variable("x"),)), 1.0),))
>>> s = Chains(ground(mln, None, queries=("P",)), chains=2, rng=0)
>>> s.n_colours, s.x.shape
(1, (2, 2))
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mlnplan.errors import HardConstraintViolation
from mlnplan.inference.tables import factor_tables

#: Hard (or strongly weighted) ground formulas with 2..ROW_BLOCK_MAX free binary atoms are
#: also moved as one variable.
ROW_BLOCK_MAX = 6
#: Free atoms that soft ground formulas with |weights| adding up to at least this read together
#: get a joint move too (a single-atom move against such weights is accepted with probability
#: about exp(-STRONG_WEIGHT)).
STRONG_WEIGHT = 2.0
#: Soft formulas with |weight| at least this are near-deterministic (a world that violates one is
#: exp(-10), about 5e-5, times as probable): chains start from a world that satisfies them, as
#: they do for the hard ones (pracmln writes probability 0 as ``logx(0) = -100``, and a chain
#: started at random among thousands of those would need many sweeps to satisfy them all).
NEAR_HARD_WEIGHT = 10.0
#: How a sweep runs (:class:`Chains`).
BACKENDS = ("numpy", "numba")
#: The numba backend is picked when numpy's sweeps would take longer than this (seconds on one
#: core): importing numba and loading its compiled sweep from the cache cost about 0.9 s of CPU
#: on the 2-core development machine (``benchmarks/samplers.py --only backends``).
NUMBA_AFTER_SECONDS = 1.0
#: numpy's cost model, measured with ``benchmarks/samplers.py --only backends``: seconds per
#: group and sweep (the call overhead), and per (variable, row) entry, chain and state.
GROUP_SECONDS = 8e-5
ENTRY_SECONDS = 2e-8


def choose_backend(chains, sweeps: int) -> str:
    """``"numba"`` if it is installed and ``sweeps`` numpy sweeps of ``chains`` would take more
    than :data:`NUMBA_AFTER_SECONDS`, else ``"numpy"``."""
    from mlnplan.inference.kernels import available

    if not available():
        return "numpy"
    return "numba" if chains.numpy_seconds(sweeps) > NUMBA_AFTER_SECONDS else "numpy"


@dataclass(eq=False)
class _Group:
    """Variables of one kind in one colour class, with the factor rows they touch.

    Rows are numbered over all tables together; the entries (a touched row and the variable
    touching it) are sorted by variable, for ``reduceat``.
    """

    atoms: np.ndarray = field(repr=False)     # (V, k) atom ids
    states: np.ndarray = field(repr=False)    # (n_states, k) int8
    primary: bool                             # binary atoms and blocks: estimates come from here
    binary: bool                              # single atoms (the fast path)
    rows: np.ndarray = field(repr=False)      # (E,) global row of each entry
    var: np.ndarray = field(repr=False)       # (E,) local variable of each entry, sorted
    keep: np.ndarray = field(repr=False)      # (E,) int32 mask: the row's bits of other atoms
    bits: np.ndarray = field(repr=False)      # (n_states, E) int32: each state's bits
    offset: np.ndarray = field(repr=False)    # (E,) start of the row's truth table
    hard: np.ndarray = field(repr=False)      # (E,) the row is hard
    starts: np.ndarray = field(repr=False)    # (P,) reduceat starts
    present: object = field(repr=False)       # (P,) variables with entries, or slice(None)
    columns: np.ndarray = field(repr=False)   # arange(E)
    weight: np.ndarray = field(default=None, repr=False)  # (E,) the rows' soft weights
    want: np.ndarray = field(default=None, repr=False)    # (E,) value a selected row keeps
    any_hard: bool = False
    # small binary groups: entry -> variable incidence as (E, V) matrices, so a variable's sum
    # over its entries is one matmul (reduceat and scattering into the present variables: five)
    dense: bool = False
    inc: np.ndarray = field(default=None, repr=False)     # (E, V) 1.0 at (entry, its variable)
    winc: np.ndarray = field(default=None, repr=False)    # (E, V) the entry's weight there
    hinc: np.ndarray = field(default=None, repr=False)    # (E, V) 1.0 at hard entries


#: Binary groups with (entries x variables) up to this use the dense incidence matmuls.
DENSE_MAX = 1 << 14


def _variables(net, tables, linked):
    """Variables as (kind, atoms) and the primary variable of each atom."""
    n = net.n_atoms
    unknown = np.isnan(net.evidence)
    in_block = np.zeros(n, dtype=bool)
    for ids in net.blocks:
        in_block[ids] = True
    read = np.zeros(n, dtype=bool)
    for t in tables:
        read[t.atoms.reshape(-1)] = True
    for ids in linked:
        read[np.asarray(ids, dtype=np.int64)] = True
    free = unknown & ~in_block
    out = [(("bin",), np.array([a], dtype=np.int64)) for a in np.flatnonzero(free & read)]
    for ids, ex in zip(net.blocks, net.exhaustive):
        out.append((("block", len(ids), bool(ex)), np.asarray(ids, dtype=np.int64)))
    # atom sets of hard rows, and of soft rows whose weights on that set add up to
    # STRONG_WEIGHT or more (two friendships 1.58 each between the same two people)
    strength: dict = {}
    for t in tables:
        mask = free[t.atoms]
        count = mask.sum(axis=1)
        for r in np.flatnonzero(count >= 2).tolist():
            ids = tuple(sorted(set(t.atoms[r][mask[r]].tolist())))
            if len(ids) <= ROW_BLOCK_MAX:
                strength[ids] = strength.get(ids, 0.0) + (np.inf if t.hard else
                                                          abs(float(t.weights[r])))
    for ids, w in strength.items():
        if len(ids) >= 2 and w >= STRONG_WEIGHT:
            out.append((("row", len(ids)), np.array(ids, dtype=np.int64)))
    return out


def _states(kind) -> np.ndarray:
    if kind[0] == "bin":
        return np.array([[0], [1]], dtype=np.int8)
    if kind[0] == "block":
        m, exhaustive = kind[1], kind[2]
        eye = np.eye(m, dtype=np.int8)
        return eye if exhaustive else np.vstack([eye, np.zeros((1, m), dtype=np.int8)])
    k = kind[1]
    return ((np.arange(1 << k)[:, None] >> np.arange(k)) & 1).astype(np.int8)


def _memberships(variables, n_atoms):
    """CSR atom -> (variable, position in it)."""
    var = np.concatenate([np.full(len(a), v, dtype=np.int64) for v, (_, a) in
                          enumerate(variables)]) if variables else np.zeros(0, np.int64)
    pos = np.concatenate([np.arange(len(a), dtype=np.int64) for _, a in variables]) \
        if variables else np.zeros(0, np.int64)
    atom = np.concatenate([a for _, a in variables]) if variables else np.zeros(0, np.int64)
    order = np.argsort(atom, kind="stable")
    counts = np.bincount(atom, minlength=n_atoms)
    start = np.concatenate([[0], np.cumsum(counts)])
    return var[order], pos[order], counts, start


def _touches(atoms, n_slots, memb):
    """Every (row, slot, variable, position) where a variable's atom sits in a row."""
    mvar, mpos, counts, start = memb
    flat = atoms.reshape(-1)
    c = counts[flat]
    reps = np.repeat(np.arange(flat.shape[0]), c)
    if reps.size == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z, z
    first = np.repeat(start[flat], c)
    offset = np.arange(reps.shape[0]) - np.repeat(np.cumsum(c) - c, c)
    k = first + offset
    return reps // n_slots, reps % n_slots, mvar[k], mpos[k]


def _colour(n_vars, pairs) -> np.ndarray:
    """Greedy colouring (largest degree first) of the conflict graph given as edge pairs."""
    colour = np.full(n_vars, -1, dtype=np.int64)
    if n_vars == 0:
        return colour
    if pairs.size:
        u, v = pairs[:, 0], pairs[:, 1]
        keep = u != v
        u, v = np.concatenate([u[keep], v[keep]]), np.concatenate([v[keep], u[keep]])
        key = np.unique(u * n_vars + v)
        u, v = key // n_vars, key % n_vars
    else:
        u = v = np.zeros(0, dtype=np.int64)
    deg = np.bincount(u, minlength=n_vars)
    start = np.concatenate([[0], np.cumsum(deg)]).tolist()
    nbrs = v.tolist()
    col = [-1] * n_vars
    for node in np.argsort(-deg, kind="stable").tolist():
        used = {col[w] for w in nbrs[start[node]:start[node + 1]]}
        c = 0
        while c in used:
            c += 1
        col[node] = c
    colour[:] = col
    return colour


def _any_per(flags: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """``flags`` (..., E) or-ed over the entries of each variable (last axis)."""
    return np.logical_or.reduceat(flags, starts, axis=-1)


class Chains:
    """``chains`` Markov chains over ``net``, updated a colour class at a time.

    Parameters
    ----------
    net : GroundNetwork
    chains : int
    rng : int or numpy.random.Generator
    linked : iterable of arrays of atom ids
        Atoms read by ground-formula queries (sampled even if no factor reads them).
    tables : tuple of Table, optional
        The factor tables (default: :func:`~mlnplan.inference.tables.factor_tables`).
    backend : {"numpy", "numba"}
        How a sweep runs: numpy calls per colour class, or one compiled loop
        (:mod:`mlnplan.inference.kernels`; numba must be installed). Both make the same moves;
        their random streams differ. :func:`choose_backend` picks one for a run.

    Attributes
    ----------
    x : ndarray (n_chains, n_atoms) of int8
        The current worlds (evidence included; atoms nothing reads stay at 0).
    rb : ndarray (n_chains, n_atoms)
        After a recorded Gibbs sweep: each atom's conditional probability of being true given
        the rest (evidence: its value; atoms nothing reads: their prior, or 1/2).
    """

    def __init__(self, net, *, chains=1, rng=None, linked=(), tables=None, backend="numpy"):
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, not {backend!r}")
        self.net = net
        self.backend = backend
        self._flat = None
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.tables = factor_tables(net) if tables is None else tables
        self.n_chains = int(chains)
        # one row space over all tables: row r of table k is global row first[k] + r
        sizes = [t.n_rows for t in self.tables]
        self.first = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        n_rows = int(self.first[-1])
        tsize = [t.truth.shape[0] for t in self.tables]
        tstart = np.concatenate([[0], np.cumsum(tsize)]).astype(np.int32)
        self.truth = np.concatenate([t.truth for t in self.tables]) if self.tables else \
            np.zeros(0, dtype=np.int8)
        self.offset = np.concatenate([np.full(t.n_rows, tstart[k], dtype=np.int32)
                                      for k, t in enumerate(self.tables)]) if n_rows else \
            np.zeros(0, dtype=np.int32)
        self.hard = np.concatenate([np.full(t.n_rows, t.hard) for t in self.tables]) \
            if n_rows else np.zeros(0, dtype=bool)
        self.weight = np.concatenate([t.weights for t in self.tables]) if n_rows else \
            np.zeros(0)
        variables = _variables(net, self.tables, linked)
        memb = _memberships(variables, net.n_atoms)
        parts = [_touches(t.atoms, t.n_slots, memb) for t in self.tables]
        touches = tuple(np.concatenate([p[i] + (self.first[k] if i == 0 else 0)
                                        for k, p in enumerate(parts)]) if parts else
                        np.zeros(0, dtype=np.int64) for i in range(4))
        # conflicts: variables touching one row
        pairs = [np.zeros((0, 2), dtype=np.int64)]
        rows, _, var, _ = touches
        if rows.size:
            order = np.lexsort((var, rows))
            r, v = rows[order], var[order]
            for d in range(1, int(np.bincount(r).max())):
                same = r[d:] == r[:-d]
                pairs.append(np.stack([v[:-d][same], v[d:][same]], axis=1))
        colour = _colour(len(variables), np.concatenate(pairs))
        self.n_colours = int(colour.max()) + 1 if len(variables) else 0
        self.n_variables = len(variables)
        self.classes = []
        for c in range(self.n_colours):
            by_kind: dict = {}
            for v in np.flatnonzero(colour == c).tolist():
                by_kind.setdefault(variables[v][0], []).append(v)
            self.classes.append([self._group(kind, vs, variables, touches)
                                 for kind, vs in by_kind.items()])
        self._refresh_weights()
        self.prior = np.where(np.isnan(net.prior), 0.5, net.prior)
        base = np.nan_to_num(net.evidence, nan=0.0)
        self.rb = np.repeat(np.where(np.isnan(net.evidence), self.prior, base)[None],
                            self.n_chains, axis=0)
        self.x = np.repeat(base.astype(np.int8)[None], self.n_chains, axis=0)
        self._start()

    # ------------------------------------------------------------------ construction

    def _group(self, kind, vs, variables, touches) -> _Group:
        states = _states(kind)
        atoms = np.stack([variables[v][1] for v in vs])
        lookup = np.full(len(variables), -1, dtype=np.int64)
        lookup[vs] = np.arange(len(vs))
        rows, slots, var, pos = touches
        mine = lookup[var] >= 0 if var.size else np.zeros(0, dtype=bool)
        r, sl, lv, p = rows[mine], slots[mine], lookup[var[mine]], pos[mine]
        n_rows = max(int(self.first[-1]), 1)
        uniq, idx = np.unique(lv * n_rows + r, return_inverse=True)
        e_var, e_row = uniq // n_rows, uniq % n_rows
        masks = np.zeros((uniq.shape[0], atoms.shape[1]), dtype=np.int64)
        np.bitwise_or.at(masks, (idx, p), np.left_shift(1, sl))
        clear = np.bitwise_or.reduce(masks, axis=1) if uniq.size else np.zeros(0, np.int64)
        present, starts = np.unique(e_var, return_index=True)
        if present.shape[0] == len(vs):
            present = slice(None)  # every variable has entries: no fancy indexing
        g = _Group(atoms=atoms, states=states, primary=kind[0] != "row",
                   binary=kind[0] == "bin", rows=e_row, var=e_var,
                   keep=(~clear).astype(np.int32),
                   bits=(states.astype(np.int64) @ masks.T).astype(np.int32),
                   offset=self.offset[e_row], hard=self.hard[e_row], starts=starts,
                   present=present, columns=np.arange(e_row.shape[0]),
                   any_hard=bool(self.hard[e_row].any()))
        if g.binary and e_row.shape[0] * len(vs) <= DENSE_MAX:
            g.dense = True
            g.inc = np.zeros((e_row.shape[0], len(vs)))
            g.inc[np.arange(e_row.shape[0]), e_var] = 1.0
            g.hinc = g.inc * g.hard[:, None]
        return g

    def _refresh_weights(self) -> None:
        if self._flat is not None:
            rows = self._flat["erow"]
            self._flat["eweight"] = np.ascontiguousarray(self.weight[rows], dtype=float)
            self._flat["ewant"] = np.where(self.hard[rows], 1, self.weight[rows] > 0).astype(np.int8)
        for groups in self.classes:
            for g in groups:
                g.weight = self.weight[g.rows]
                g.want = np.where(self.hard[g.rows], 1, self.weight[g.rows] > 0).astype(np.int8)
                if g.dense:
                    g.winc = g.inc * np.where(g.hard, 0.0, g.weight)[:, None]

    def _start(self):
        """Feasible worlds: random, or MaxWalkSAT on the hard formulas (one search per chain)."""
        net, rng = self.net, self.rng
        unknown = np.flatnonzero(np.isnan(net.evidence))
        for c in range(self.n_chains):
            self.x[c, unknown] = rng.integers(0, 2, unknown.shape[0])
            for ids, ex in zip(net.blocks, net.exhaustive):
                self.x[c, ids] = 0
                k = int(rng.integers(0, len(ids) + (0 if ex else 1)))
                if k < len(ids):
                    self.x[c, ids[k]] = 1
        start_groups = tuple(g for g in net.groups if g.hard or abs(g.weight) >= NEAR_HARD_WEIGHT)
        if start_groups:
            from dataclasses import replace

            from mlnplan.inference.maxwalksat import maxwalksat

            # the hard formulas, and the near-deterministic soft ones with their weights
            hard_net = replace(net, groups=start_groups, prior=np.full(net.n_atoms, np.nan))
            for c in range(self.n_chains):
                try:
                    world = maxwalksat(hard_net, seed=rng, restarts=3).world
                except HardConstraintViolation:
                    raise HardConstraintViolation(
                        "no world satisfies the hard formulas given the evidence (the samplers "
                        "found none; exact inference can tell for sure)") from None
                self.x[c, unknown] = world[unknown].astype(np.int8)
        codes = [t.codes(self.x).astype(np.int32) for t in self.tables]
        self.codes = np.concatenate(codes, axis=1) if codes else \
            np.zeros((self.n_chains, 0), dtype=np.int32)

    # ------------------------------------------------------------------ moves

    def set_weights(self, group_weights) -> None:
        """Replace the soft weights: one per factor group of the network (soft evidence kept)."""
        gw = np.asarray(group_weights, dtype=float)
        for k, t in enumerate(self.tables):
            if not t.hard and (t.group_index >= 0).all():
                self.weight[self.first[k]:self.first[k + 1]] = gw[t.group_index]
        self._refresh_weights()

    def _update_dense(self, g: _Group, selected, record: bool):
        """:meth:`_update_binary` for small groups: sums over entries as matmuls."""
        base = self.codes[:, g.rows]
        base &= g.keep
        i0 = base + g.offset
        bit = g.bits[1]
        t0, t1 = self.truth[i0], self.truth[i0 + bit]
        if selected is None:
            logit = (t1 - t0) @ g.winc
            if g.any_hard:
                logit[((t0 == 0) @ g.hinc) > 0] = np.inf
                logit[((t1 == 0) @ g.hinc) > 0] = -np.inf
            p1 = np.tanh(logit * 0.5)  # the logistic function, without exp's overflow
            p1 += 1.0
            p1 *= 0.5
        else:
            sel = selected[:, g.rows]
            p1 = np.full((self.n_chains, g.atoms.shape[0]), 0.5)
            p1[((sel & (t0 != g.want)) @ g.inc) > 0] = 1.0
            p1[((sel & (t1 != g.want)) @ g.inc) > 0] = 0.0
        new = self.rng.random(p1.shape) < p1
        self.x[:, g.atoms[:, 0]] = new
        base += new[:, g.var] * bit
        self.codes[:, g.rows] = base
        if record:
            self.rb[:, g.atoms[:, 0]] = p1

    def _update_binary(self, g: _Group, selected, record: bool):
        """:meth:`_update` for binary atoms: the log-odds of 1 against 0 (fewer numpy calls)."""
        if g.dense:
            return self._update_dense(g, selected, record)
        base = self.codes[:, g.rows] & g.keep
        i0 = base + g.offset
        bit = g.bits[1]
        t0, t1 = self.truth[i0], self.truth[i0 + bit]
        if selected is None:
            delta = np.add.reduceat((t1 - t0) * g.weight, g.starts, axis=1)
            p1 = np.zeros((self.n_chains, g.atoms.shape[0]))
            p1[:, g.present] = delta
            p1 = 1.0 / (1.0 + np.exp(-p1))
            if g.any_hard:
                no1 = _any_per(g.hard & (t1 == 0), g.starts)
                no0 = _any_per(g.hard & (t0 == 0), g.starts)
        else:
            p1 = np.full((self.n_chains, g.atoms.shape[0]), 0.5)
            sel = selected[:, g.rows]
            no1 = _any_per(sel & (t1 != g.want), g.starts)
            no0 = _any_per(sel & (t0 != g.want), g.starts)
        if selected is not None or g.any_hard:
            p1[:, g.present] = np.where(no1, 0.0, np.where(no0, 1.0, p1[:, g.present]))
        new = self.rng.random(p1.shape) < p1
        self.x[:, g.atoms[:, 0]] = new
        self.codes[:, g.rows] = base + new[:, g.var] * bit
        if record:
            self.rb[:, g.atoms[:, 0]] = p1

    def _update(self, g: _Group, selected, record: bool):
        if g.binary:
            return self._update_binary(g, selected, record)
        C, n_states, V = self.n_chains, g.states.shape[0], g.atoms.shape[0]
        base = self.codes[:, g.rows] & g.keep
        truth = self.truth[(base + g.offset)[:, None, :] + g.bits[None]]     # (C, n, E)
        score = np.zeros((C, n_states, V))
        if selected is None:
            score[:, :, g.present] = np.add.reduceat(truth * g.weight, g.starts, axis=2)
            if g.any_hard:
                bad = _any_per(g.hard & (truth == 0), g.starts)
                score[:, :, g.present] = np.where(bad, -np.inf, score[:, :, g.present])
        else:
            sel = selected[:, g.rows]
            bad = _any_per(sel[:, None, :] & (truth != g.want), g.starts)
            score[:, :, g.present] = np.where(bad, -np.inf, 0.0)
        top = score.max(axis=1, keepdims=True)
        p = np.exp(score - top)
        cum = np.cumsum(p, axis=1)
        u = self.rng.random((C, 1, V)) * cum[:, -1:, :]
        choice = np.minimum((cum < u).sum(axis=1), n_states - 1)          # (C, V)
        self.x[:, g.atoms.reshape(-1)] = g.states[choice].reshape(C, -1)
        self.codes[:, g.rows] = base + g.bits[choice[:, g.var], g.columns]
        if record and g.primary:
            prob = p / cum[:, -1:, :]
            self.rb[:, g.atoms.reshape(-1)] = np.einsum(
                "cnv,nk->cvk", prob, g.states).reshape(C, -1)

    @property
    def n_entries(self) -> int:
        """(variable, factor row) pairs a sweep reads: its work per chain."""
        return sum(int(g.rows.shape[0]) for groups in self.classes for g in groups)

    @property
    def n_groups(self) -> int:
        """Groups (a colour class and a kind of variable): numpy calls per sweep / ~20."""
        return sum(len(groups) for groups in self.classes)

    def numpy_seconds(self, sweeps: int) -> float:
        """Estimated seconds of ``sweeps`` sweeps with the numpy backend (one core)."""
        work = sum(int(g.rows.shape[0]) * g.states.shape[0] for gs in self.classes for g in gs)
        return sweeps * (self.n_groups * GROUP_SECONDS + work * self.n_chains * ENTRY_SECONDS)

    def _compiled(self, selected, record: bool) -> None:
        from mlnplan.inference.kernels import compiled_sweep, flat_layout

        if self._flat is None:
            self._flat = flat_layout(self.classes)
            self._refresh_weights()
            self._kernel = compiled_sweep()
            self.truth = np.ascontiguousarray(self.truth, dtype=np.int8)
            # one chain's row codes side by side: the compiled loop runs a chain at a time
            self.codes = np.ascontiguousarray(self.codes, dtype=np.int32)
            self.x = np.ascontiguousarray(self.x, dtype=np.int8)
            self.rb = np.ascontiguousarray(self.rb, dtype=float)
        f = self._flat
        use = selected is not None
        sel = selected if use else np.zeros((1, 1), dtype=bool)
        u = self.rng.random((self.n_chains, f["ve0"].shape[0]))
        self._kernel(self.codes, self.x, self.rb, self.truth, f["erow"], f["ekeep"], f["eoff"],
                     f["ehard"], f["eweight"], f["ewant"], f["ve0"], f["ve1"], f["vns"],
                     f["vk"], f["va0"], f["vs0"], f["vb0"], f["vprim"], f["vbin"], f["vatoms"],
                     f["svals"], f["sbits"], sel, use, bool(record), u)

    def gibbs_sweep(self, record: bool = False) -> None:
        """One Gibbs sweep over every colour class; ``record``: also refresh :attr:`rb`."""
        if self.backend == "numba":
            return self._compiled(None, record)
        for groups in self.classes:
            for g in groups:
                self._update(g, None, record)

    def select(self) -> np.ndarray:
        """MC-SAT's slice: (n_chains, n_rows) the rows kept as constraints (a soft row true in
        the direction of its weight ``w`` is kept with probability 1 - exp(-|w|); every hard
        row is kept)."""
        truth = self.truth[self.codes + self.offset]
        want = np.where(self.hard, 1, self.weight > 0)
        keep = np.where(self.hard, 1.0, -np.expm1(-np.abs(self.weight)))
        return (truth == want) & (self.rng.random(truth.shape) < keep)

    def slice_sweep(self, selected) -> None:
        """One sweep of uniform moves among the worlds that keep every ``selected`` row and
        every hard row as they are (MC-SAT's SampleSAT step, without its bias)."""
        if self.backend == "numba":
            return self._compiled(np.ascontiguousarray(selected), False)
        for groups in self.classes:
            for g in groups:
                self._update(g, selected, False)


__all__ = ["Chains", "BACKENDS", "choose_backend", "NUMBA_AFTER_SECONDS", "ROW_BLOCK_MAX",
           "STRONG_WEIGHT"]
