"""MAP inference by MaxWalkSAT (Kautz, Selman & Jiang 1997) over the ground factors.

The search minimises the cost of a world: a soft factor with weight ``w > 0`` costs
``w * (1 - truth)``, one with ``w < 0`` costs ``|w| * truth``, a hard one costs a weight larger
than all soft costs together times ``1 - truth``; soft-evidence atoms cost ``-log p`` or
``-log(1 - p)``. Minimising it maximises the world's log-probability. Under
``semantics="alchemy"`` the factors are exactly Alchemy's weighted clauses; under ``"pracmln"``
they are whole formulas, and "satisfied" means the factor has no cost.

Each step picks a random costly factor and, with probability ``noise``, a random move among its
unknown atoms, otherwise the move that lowers the total cost most. A move flips a free atom or,
for an atom in a mutex block, moves the block's true value (so worlds always respect the blocks).
Restarts begin from fresh random worlds; the best world found is returned. Connected components
with at most :data:`ENUMERATE_WORLDS` worlds are solved exactly by enumeration first; the search
only runs on the larger ones. The random numbers come
from ``numpy.random.default_rng(seed)``. Unknown atoms that no factor reads are reported at their
more probable value (their soft evidence; 0 without any), as ``exact-map`` does.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> x = Variable("x")
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A", "B")),),
...           formulas=(WeightedFormula(Atom("P", (x,)), 1.0),))
>>> maxwalksat(ground(mln, None, queries=("P",)), seed=1).as_dict()
{'map': {'P(A)': 1, 'P(B)': 1}}
"""

from __future__ import annotations

import time

import numpy as np

from mlnplan.errors import HardConstraintViolation
from mlnplan.grounding.batches import batch_groups
from mlnplan.inference.result import Result
from mlnplan.inference.targets import resolve_targets

_EPS = 1e-12


class _Search:
    def __init__(self, net, rng):
        self.net, self.rng = net, rng
        self.groups = list(batch_groups(net.groups))
        unknown = np.isnan(net.evidence)
        self.block_of = np.full(net.n_atoms, -1, dtype=np.int64)
        for b, ids in enumerate(net.blocks):
            self.block_of[ids] = b
        self.free = unknown
        self.binary = np.flatnonzero(unknown & (self.block_of < 0))
        soft_total = float(sum(np.abs(b.weights).sum() for b in self.groups if not b.hard))
        has_prior = ~np.isnan(net.prior) & unknown
        p = np.clip(net.prior, 1e-300, 1 - 1e-16)
        self.prior_on = np.where(has_prior, -np.log(p), 0.0)
        self.prior_off = np.where(has_prior, -np.log1p(-p), 0.0)
        self.prior_ids = np.flatnonzero(has_prior)
        base = np.minimum(self.prior_on, self.prior_off)
        self.prior_on, self.prior_off = self.prior_on - base, self.prior_off - base
        soft_total += float(np.maximum(self.prior_on, self.prior_off).sum())
        self.hard_weight = 1.0 + soft_total
        sizes = np.array([b.n_rows for b in self.groups], dtype=np.int64)
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        # incidence: atom -> [(group index, rows)]
        self.incidence: dict[int, list[tuple[int, np.ndarray]]] = {}
        for gi, g in enumerate(self.groups):
            flat = g.atoms.reshape(-1)
            rows = np.repeat(np.arange(g.n_rows), g.atoms.shape[1])
            order = np.argsort(flat, kind="stable")
            atoms_sorted, rows_sorted = flat[order], rows[order]
            uniq, starts = np.unique(atoms_sorted, return_index=True)
            ends = np.append(starts[1:], atoms_sorted.shape[0])
            for a, s, e in zip(uniq, starts, ends):
                if unknown[a]:
                    self.incidence.setdefault(int(a), []).append((gi, np.unique(rows_sorted[s:e])))

    def factor_cost(self, b, t, rows=None):
        if b.hard:
            return self.hard_weight * (1.0 - t)
        w = b.weights if rows is None else b.weights[rows]
        return np.where(w >= 0, w * (1.0 - t), -w * t)

    def random_world(self):
        x = np.nan_to_num(self.net.evidence, nan=0.0)
        x[self.binary] = self.rng.integers(0, 2, self.binary.shape[0])
        for ids, ex in zip(self.net.blocks, self.net.exhaustive):
            x[ids] = 0.0
            k = self.rng.integers(0, len(ids) + (0 if ex else 1))
            if k < len(ids):
                x[ids[k]] = 1.0
        return x

    def costs(self, x):
        """Flat cost array over every factor of every group (groups at ``self.offsets``)."""
        parts = [self.factor_cost(g, g.truth(x)) for g in self.groups]
        return np.concatenate(parts) if parts else np.zeros(0)

    def prior_cost(self, x):
        pid = self.prior_ids
        return float(np.where(x[pid] >= 0.5, self.prior_on[pid], self.prior_off[pid]).sum())

    def moves(self, x, atom_ids):
        out = []
        for a in dict.fromkeys(int(i) for i in atom_ids if self.free[i]):
            b = self.block_of[a]
            if b < 0:
                out.append(((a,), (1.0 - x[a],)))
                continue
            ids = self.net.blocks[b]
            cur = ids[x[ids] >= 0.5]
            if x[a] < 0.5:
                out.append(((a, *map(int, cur)), (1.0,) + (0.0,) * cur.shape[0]))
            elif self.net.exhaustive[b]:
                out.extend(((a, int(o)), (0.0, 1.0)) for o in ids if o != a)
            else:
                out.append(((a,), (0.0,)))
        return out

    def delta(self, x, costs, move):
        atoms, values = move
        affected: dict[int, list[np.ndarray]] = {}
        for a in atoms:
            for gi, rows in self.incidence.get(a, ()):
                affected.setdefault(gi, []).append(rows)
        old = x[list(atoms)].copy()
        x[list(atoms)] = values
        d = 0.0
        changes = []
        for gi, parts in affected.items():
            rows = np.unique(np.concatenate(parts)) if len(parts) > 1 else parts[0]
            g = self.groups[gi]
            new = self.factor_cost(g, g.compiled.evaluate(x[g.atoms[rows]]), rows)
            d += float(new.sum() - costs[self.offsets[gi] + rows].sum())
            changes.append((gi, rows, new))
        for a, v, o in zip(atoms, values, old):
            on_new, on_old = v >= 0.5, o >= 0.5
            d += (self.prior_on[a] if on_new else self.prior_off[a]) - (
                self.prior_on[a] if on_old else self.prior_off[a])
        x[list(atoms)] = old
        return d, changes

    def run(self, max_flips, noise):
        x = self.random_world()
        costs = self.costs(x)
        total = float(costs.sum()) + self.prior_cost(x)
        free_ids = np.flatnonzero(self.free)
        # only the unknown atoms change: remember those, not the whole world
        best, best_vals, flips = total, x[free_ids].copy(), 0
        for flips in range(1, max_flips + 1):
            if best <= _EPS:
                break
            bad = np.flatnonzero(costs > _EPS)
            pid = self.prior_ids
            prior_bad = pid[np.where(x[pid] >= 0.5, self.prior_on[pid], self.prior_off[pid]) > _EPS]
            n_bad = bad.shape[0] + prior_bad.shape[0]
            if n_bad == 0:
                break
            k = int(self.rng.integers(0, n_bad))
            if k < bad.shape[0]:
                f = bad[k]
                gi = int(np.searchsorted(self.offsets, f, side="right")) - 1
                candidates = self.moves(x, self.groups[gi].atoms[f - self.offsets[gi]])
            else:
                candidates = self.moves(x, [prior_bad[k - bad.shape[0]]])
            if not candidates:
                continue
            if self.rng.random() < noise:
                move = candidates[int(self.rng.integers(0, len(candidates)))]
                d, changes = self.delta(x, costs, move)
            else:
                scored = [(self.delta(x, costs, m), m) for m in candidates]
                ds = np.array([s[0][0] for s in scored])
                choice = self.rng.choice(np.flatnonzero(ds <= ds.min() + _EPS))
                (d, changes), move = scored[int(choice)]
            x[list(move[0])] = move[1]
            for gi, rows, new in changes:
                costs[self.offsets[gi] + rows] = new
            total += d
            if total < best - _EPS:
                best, best_vals = total, x[free_ids].copy()
        x[free_ids] = best_vals
        return best, x, flips


    def polish(self, x, total, *, size: int = 12, steps: int | None = None):
        """Large-neighbourhood descent from the world ``x`` (cost ``total``): pick a connected
        set of up to ``size`` free binary atoms (breadth first through the factors, from a
        random atom), score all ``2**size`` assignments of it with the rest of ``x`` fixed (the
        factors that read it, vectorised over the assignments) and take the best one.

        Single flips cannot move a cluster of atoms whose members each prefer to agree with
        the others (a group of friends that should all start smoking, each flip also paying
        for ``Smokes(x) => Cancer(x)`` until ``Cancer`` follows): the walk reaches such a world
        only by luck, this step by enumeration. Stops after ``steps`` steps (default: the
        number of binary atoms) or once that many in a row changed nothing."""
        binary = self.binary
        n = int(binary.shape[0])
        if n == 0:
            return x, total
        size = min(size, n)
        steps = 2 * n if steps is None else steps
        is_binary = np.zeros(self.net.n_atoms, dtype=bool)
        is_binary[binary] = True
        where = np.full(self.net.n_atoms, -1, dtype=np.int64)
        bits_of = {}
        quiet = 0
        for _ in range(steps):
            if quiet >= n:
                break
            chosen = [int(binary[int(self.rng.integers(0, n))])]
            seen = set(chosen)
            k = 0
            while k < len(chosen) and len(chosen) < size:
                for gi, rows in self.incidence.get(chosen[k], ()):
                    for b in self.groups[gi].atoms[rows].reshape(-1).tolist():
                        if b not in seen and is_binary[b] and len(chosen) < size:
                            seen.add(b)
                            chosen.append(b)
                k += 1
            m = len(chosen)
            if m not in bits_of:
                bits_of[m] = ((np.arange(2 ** m)[:, None] >> np.arange(m)) & 1).astype(float)
            bits = bits_of[m]
            ids = np.array(chosen, dtype=np.int64)
            where[ids] = np.arange(m)
            affected: dict[int, list] = {}
            for a in chosen:
                for gi, rows in self.incidence.get(a, ()):
                    affected.setdefault(gi, []).append(rows)
            cost = bits @ (self.prior_on[ids] - self.prior_off[ids]) + self.prior_off[ids].sum()
            for gi, parts in affected.items():
                g = self.groups[gi]
                rows = np.unique(np.concatenate(parts))
                atoms = g.atoms[rows]
                j = where[atoms]
                vals = np.where(j >= 0, bits[:, np.maximum(j, 0)], x[atoms])
                cost = cost + self.factor_cost(g, g.compiled.evaluate(vals), rows).sum(axis=1)
            where[ids] = -1
            now = int((x[ids] >= 0.5) @ (1 << np.arange(m)))
            low = float(cost.min())
            if cost[now] <= low + _EPS:
                quiet += 1
                continue
            ties = np.flatnonzero(cost <= low + _EPS)
            pick = int(ties[int(self.rng.integers(0, ties.shape[0]))])
            x[ids] = bits[pick]
            total += low - float(cost[now])
            quiet = 0
        return x, total


#: Upper bound of the default flips per restart (a flip costs tens of microseconds).
MAX_DEFAULT_FLIPS = 100_000


def default_max_flips(n_unknown: int) -> int:
    """``20 * n_unknown`` flips per restart, at least 200 and at most :data:`MAX_DEFAULT_FLIPS`
    (with 10 200 unknown atoms the uncapped default of 204 000 flips x 5 restarts took 76 s)."""
    return int(min(MAX_DEFAULT_FLIPS, max(200, 20 * int(n_unknown))))


def _unread(net) -> np.ndarray:
    """Ids of the unknown atoms outside mutex blocks that no ground factor reads."""
    read = np.zeros(net.n_atoms, dtype=bool)
    for g in net.groups:
        read[g.atoms.reshape(-1)] = True
    for ids in net.blocks:
        read[ids] = True
    return np.flatnonzero(np.isnan(net.evidence) & ~read)


def maxwalksat(net, *, queries=None, seed=None, max_flips=None, restarts=None,
               noise: float = 0.5) -> Result:
    """MAP world by MaxWalkSAT with restarts (module docstring).

    Parameters
    ----------
    net : GroundNetwork
    queries : optional
        What to report (default: the network's queries, else every unknown atom).
    seed : int or numpy.random.Generator, optional
    max_flips : int, optional
        Flips per restart; default :func:`default_max_flips` (``20 *`` the unknown atoms, at
        least 200 and at most 100 000, so a search ends within about a minute).
    restarts : int, optional
        Number of independent searches (default 5).
    noise : float
        Probability of a random move instead of the greedy one.
    """
    from mlnplan.inference.exact import check_weights

    t0 = time.perf_counter()
    check_weights(net)  # the hard weight is 1 + the sum of the soft ones: it must be finite
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    targets = resolve_targets(net, queries)
    # small connected components are solved exactly; the search runs on the others only
    fixed, rest = split_components(net, linked=[t.ids for t in targets if t.ids is not None],
                                   rng=rng)
    searched = int(np.isnan(rest.evidence).sum())
    total_flips = 0
    best_x = rest.base_world()
    if searched:
        search = _Search(rest, rng)
        max_flips = default_max_flips(searched) if max_flips is None else int(max_flips)
        restarts = 5 if restarts is None else max(1, int(restarts))
        best = np.inf
        for _ in range(restarts):
            cost, x, flips = search.run(max_flips, noise)
            total_flips += flips
            if cost < best:
                best, best_x = cost, x
            if best <= _EPS:
                break
        if best > _EPS:  # large-neighbourhood descent from the best world (_Search.polish)
            best_x = best_x.copy()
            best_x, best = search.polish(best_x, best)
    # atoms no factor reads (nor a block) do not change the cost but for their soft evidence:
    # report them at their most probable value, 0 on a tie, as exact-map does, not at the
    # random value the search left them at
    best_x = best_x.copy()
    isolated = _unread(net)
    p = np.where(np.isnan(net.prior[isolated]), 0.5, net.prior[isolated])
    best_x[isolated] = (p > 0.5).astype(float)
    hard_left = sum(int((g.truth(best_x) < 1.0).sum()) for g in net.groups if g.hard)
    if hard_left:
        raise HardConstraintViolation(
            f"MaxWalkSAT found no world satisfying every hard formula ({hard_left} hard groundings "
            "still false); the evidence may contradict them (exact inference can tell)")
    values = {t.key: float(t.value(best_x[None, :])[0]) for t in targets}
    return Result(method="map", marginals=values, map=values, world=best_x,
                  n_ground_atoms=net.n_atoms, n_ground_factors=net.n_factors,
                  seconds=time.perf_counter() - t0,
                  diagnostics={"cost": world_cost(net, best_x), "flips": total_flips,
                               "searched_atoms": searched, "enumerated_components": fixed,
                               "log_weight": float(net.log_weight(best_x))})


#: Connected components with at most this many worlds are solved by enumeration, not searched.
ENUMERATE_WORLDS = 2 ** 14


def best_world(net, comp, rng=None) -> tuple[np.ndarray, np.ndarray]:
    """The most probable assignment of one component by enumeration: (atom ids, values).

    Ties: the first world in enumeration order, or with ``rng`` one of the tied worlds drawn
    uniformly (reservoir sampling over the chunks), as a search would land on any of them.
    """
    from mlnplan.inference.exact import _Enumeration

    en = _Enumeration(net, comp)
    best, best_w, ties = -np.inf, None, 0
    for w, lw in en.chunks():
        top = float(lw.max())
        if top == -np.inf or top < best - 1e-9:
            continue
        if top > best + 1e-9:
            best, ties, best_w = top, 0, None
        tied = np.flatnonzero(lw >= best - 1e-9)
        if rng is None:
            if best_w is None:
                best_w = w[tied[0]].copy()
            continue
        ties += tied.shape[0]
        # keep the chunk's pick with probability (its ties) / (all ties so far)
        if rng.random() * ties < tied.shape[0]:
            best_w = w[tied[int(rng.integers(0, tied.shape[0]))]].copy()
    if best_w is None:
        raise HardConstraintViolation("no world satisfies the hard formulas given the evidence")
    return en.cols, best_w


def split_components(net, *, linked=(), limit: int | None = None, rng=None):
    """Solve the components with at most ``limit`` worlds exactly (ties drawn with ``rng``;
    and the atoms nothing reads); returns their number and the network that is left: those atoms fixed to their best
    values in its evidence, and only the factor rows and blocks of the larger components."""
    from dataclasses import replace

    from mlnplan.inference.components import decompose, isolated_probability

    limit = ENUMERATE_WORLDS if limit is None else limit
    dec = decompose(net, linked=linked)
    small = [c for c in dec.components if c.n_worlds <= limit]
    if not small and not dec.isolated.size:
        return 0, net
    evidence = net.evidence.copy()
    # atoms nothing reads: their more probable value (0 on a tie, as exact-map)
    evidence[dec.isolated] = (isolated_probability(net, dec) > 0.5).astype(float)
    for comp in small:
        ids, values = best_world(net, comp, rng)
        evidence[ids] = values
    unknown = np.isnan(evidence)
    groups = []
    for g in net.groups:
        keep = unknown[g.atoms].any(axis=1) if g.atoms.size else np.zeros(0, dtype=bool)
        if keep.all():
            groups.append(g)
        elif keep.any():
            groups.append(replace(g, atoms=g.atoms[keep], bindings=g.bindings[keep]
                                  if g.bindings is not None else None))
    keep_b = [b for b, ids in enumerate(net.blocks) if unknown[ids].all()]
    prior = np.where(unknown, net.prior, np.nan)
    return len(small), replace(net, evidence=evidence, prior=prior, groups=tuple(groups),
                               blocks=tuple(net.blocks[b] for b in keep_b),
                               exhaustive=net.exhaustive[keep_b] if keep_b else
                               np.zeros(0, dtype=bool))


def world_cost(net, x) -> float:
    """The cost MaxWalkSAT minimises (module docstring) of the world ``x``, hard factors not
    counted (a returned world satisfies them)."""
    total = 0.0
    for g in net.groups:
        if g.hard or not g.n_groundings:
            continue
        t = g.truth(x)
        total += float((g.weight * (1.0 - t)).sum() if g.weight >= 0 else (-g.weight * t).sum())
    unknown = np.isnan(net.evidence) & ~np.isnan(net.prior)
    p = np.clip(net.prior[unknown], 1e-300, 1 - 1e-16)
    on = x[unknown] >= 0.5
    cost = np.where(on, -np.log(p), -np.log1p(-p)) - np.minimum(-np.log(p), -np.log1p(-p))
    total += float(cost.sum())
    return 0.0 if abs(total) < 1e-9 else total


__all__ = ["maxwalksat", "default_max_flips", "MAX_DEFAULT_FLIPS", "ENUMERATE_WORLDS", "best_world",
           "split_components", "world_cost"]
