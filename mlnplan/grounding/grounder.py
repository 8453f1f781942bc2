"""Grounding: an MLN plus evidence to a :class:`~mlnplan.grounding.network.GroundNetwork`.

For every expanded template (:mod:`mlnplan.grounding.templates`) the grounder

1. finds the variable bindings the evidence does not decide by a *join*
   (:mod:`mlnplan.grounding.joins`): every literal ``L`` of the formula whose value alone can
   decide the formula (a conjunct of a conjunction, a disjunct of a disjunction, the antecedent
   atoms of an implication) restricts its variables to the tuples where ``L`` is not already at
   that deciding value; these relations are read from the predicate's sparse evidence relations
   (:mod:`mlnplan.grounding.sparse`: sorted id arrays per truth value, never the dense N²
   tensor) and joined (sort + ``searchsorted``, anti-joins for the relations kept as their
   complement), and only the variables no such literal mentions are crossed with their domains;
2. decides equalities between variables per binding and specialises the formula per pattern of
   equality values (so ``x != y`` costs nothing at inference time);
3. computes the atom ids of every slot vectorised (``ravel_multi_index`` over the domains);
4. bounds every grounding's truth value given the evidence (unknown atoms in [0, 1]) and drops the
   groundings whose value is already fixed; a fixed hard grounding that is not true raises
   :class:`~mlnplan.errors.HardConstraintViolation`.

Before allocating, the number of ground atoms and every formula's candidate groundings are checked
against ``max_atoms`` / ``max_groundings`` (:mod:`mlnplan.grounding.limits`).

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Implies, Variable
>>> from mlnplan.logic import Database, GroundAtom
>>> x = Variable("x")
>>> mln = MLN(predicates=(Predicate("S", (Argument("p"),)), Predicate("C", (Argument("p"),))),
...           domains=(("p", ("A", "B")),),
...           formulas=(WeightedFormula(Implies(Atom("S", (x,)), Atom("C", (x,))), 1.0),))
>>> db = Database(evidence=((GroundAtom("S", ("A",)), 0.0),))
>>> ground(mln, db, queries=("C",), closed_world=False).n_factors
1
"""

from __future__ import annotations

import math

import numpy as np

from mlnplan.errors import GroundingError, HardConstraintViolation, InvalidOptionError
from mlnplan.grounding.domains import build_domains
from mlnplan.grounding.evaluator import compile_formula, simplify_constants
# cross, guards, deciding_relations, relation, natural_join: re-exported for the modules that
# import them from here
from mlnplan.grounding.joins import (  # noqa: F401
    binding_chunks, cross, deciding_relations, guards, join, natural_join, relation,
)
from mlnplan.grounding.limits import check_atoms, check_cells, check_groundings, grounding_limit
from mlnplan.grounding.network import AtomLayout, FactorGroup, GroundNetwork
from mlnplan.grounding.sparse import EvidenceIndex
from mlnplan.grounding.queries import Query, parse_query, query_atoms, str_safe
from mlnplan.grounding.templates import ExpandedFormula, expand_formulas
from mlnplan.grounding.worlds import assign_evidence, closed_predicates
from mlnplan.logic.database import Database, GroundAtom
from mlnplan.logic.formulas import (
    And, Atom, Equals, Formula, Iff, Implies, Not, Or, Truth,
)
from mlnplan.logic.mln import MLN
from mlnplan.logic.terms import Constant

LOGICS = ("fol", "fuzzy")
_MAX_ROWS = 1 << 20  # bindings handled at a time (their arrays stay in the tens of MiB)
_MAX_CELLS = 1 << 22  # slot entries (rows x slots) evaluated at a time


def ground(mln: MLN, db: Database | None = None, *, queries=(), closed_world=None, open_world=(),
           closed=(), logic: str = "fol", semantics: str = "pracmln",
           simplify: bool = True, max_atoms: int | None = None,
           max_groundings: int | None = None,
           max_templates: int | None = None, context: bool = False) -> GroundNetwork:
    """Ground ``mln`` with the evidence ``db``.

    Parameters
    ----------
    mln : MLN
    db : Database, list of one Database, or None
    queries : iterable
        Query specifications (:func:`~mlnplan.grounding.queries.parse_query`); their predicates
        are open-world and their constants join the domains.
    closed_world : None, bool
        The world assumption (:mod:`mlnplan.grounding.worlds`).
    open_world, closed : iterable of str
        Predicates to open / close, overriding ``closed_world``.
    logic : {"fol", "fuzzy"}
    semantics : {"pracmln", "alchemy"}
        Keep soft formulas whole, or split them into clauses (:mod:`mlnplan.grounding.clauses`).
    simplify : bool
        Drop the groundings the evidence decides (keep them for learning).
    max_atoms, max_groundings, max_templates : int, optional
        Size limits (:mod:`mlnplan.grounding.limits`): ground atoms in all (default ``2**24``),
        candidate groundings of one formula and ground factors in all (``2**24``), copies of one
        formula made by its ``+x`` variables or by one quantifier (``2**17``).
    context : bool
        Ground only the query's context (:mod:`mlnplan.grounding.context`): the groundings
        connected to a query atom through unknown atoms; answers about the queries are the full
        network's, ``net.context`` reports the sizes. Needs ``queries`` and ``simplify``.

    Returns
    -------
    GroundNetwork

    Raises
    ------
    HardConstraintViolation
        If the evidence falsifies a grounding of a hard formula.
    GroundingTooLargeError
        If the network would exceed ``max_atoms``, ``max_groundings`` or ``max_templates``;
        checked before the arrays (or formula copies) are made.
    """
    if logic not in LOGICS:
        raise GroundingError(f"unknown logic {logic!r}; known: {', '.join(LOGICS)}")
    db = _one_database(db)
    queries = _names_or_items(queries, "queries")
    open_world = _names_or_items(open_world, "open_world")
    closed = _names_or_items(closed, "closed")
    parsed = tuple(parse_query(q, mln) for q in queries)
    qpreds = set().union(*(q.predicates for q in parsed)) if parsed else set()
    domains = build_domains(mln, db, query_atoms=query_atoms(parsed))
    check_atoms(mln, domains, max_atoms=max_atoms)
    limit = grounding_limit(max_groundings)
    layout = AtomLayout.build(mln, domains)
    closed_set = closed_predicates(mln, db, query_predicates=qpreds, closed_world=closed_world,
                                   open_world=tuple(open_world), closed=tuple(closed),
                                   logic=logic)
    evidence, prior, blocks, exhaustive = assign_evidence(mln, layout, db, closed=closed_set,
                                                          logic=logic)
    formulas = tuple(expand_formulas(mln, domains, semantics=semantics,
                                     max_templates=max_templates))
    index = EvidenceIndex(layout, evidence)  # sparse evidence relations, shared by the templates
    if context:
        if not simplify:
            raise InvalidOptionError("context=True needs simplify=True (the context is followed "
                                     "through the groundings the evidence leaves undecided)")
        if not parsed:
            raise InvalidOptionError("context=True needs queries: without them every unknown "
                                     "atom is asked for, and the context is the whole network")
        from mlnplan.grounding.context import check_hard_evidence, ground_context, seed_atoms

        # the full grounder raises for a hard grounding the evidence falsifies, wherever it is
        check_hard_evidence(formulas, layout, evidence, mln=mln, describe=_describe,
                            max_groundings=limit, index=index)
        groups, evidence, prior, blocks, exhaustive, outside, info = ground_context(
            formulas, layout, evidence, prior, blocks, exhaustive,
            seed_atoms(parsed, layout, mln), mln=mln, describe=_describe, max_groundings=limit,
            index=index)
        return GroundNetwork(mln=mln, layout=layout, evidence=evidence, prior=prior,
                             blocks=blocks, exhaustive=exhaustive, groups=tuple(groups),
                             formulas=formulas, queries=parsed, logic=logic,
                             semantics=semantics, closed=closed_set, context=info,
                             outside=outside)
    groups: list[FactorGroup] = []
    n_factors = n_cells = 0
    for t, ef in enumerate(formulas):
        new = ground_template(ef, t, layout, evidence, simplify=simplify, mln=mln,
                              max_groundings=limit, index=index)
        n_factors += sum(g.n_groundings for g in new)
        n_cells += sum(int(g.atoms.size) for g in new)
        where = f"the ground network (after {_describe(mln, ef)})"
        check_groundings(n_factors, max_groundings=limit, what=where)
        check_cells(n_cells, max_groundings=limit, what=where)
        groups.extend(new)
    return GroundNetwork(mln=mln, layout=layout, evidence=evidence, prior=prior, blocks=blocks,
                         exhaustive=exhaustive, groups=tuple(groups), formulas=formulas,
                         queries=parsed, logic=logic, semantics=semantics, closed=closed_set)


def _names_or_items(value, what: str) -> tuple:
    """A string (or a single query object) as a one-item tuple, ``None`` as empty; anything
    not iterable is an :class:`~mlnplan.errors.InvalidOptionError` (``"Smokes"`` was iterated
    letter by letter)."""
    if value is None:
        return ()
    if isinstance(value, (str, GroundAtom, Formula, Query)):
        return (value,)
    try:
        return tuple(value)
    except TypeError:
        raise InvalidOptionError(f"{what} must be a string or a list of them, not "
                                 f"{type(value).__name__}") from None


def _one_database(db):
    if db is None:
        return Database()
    if isinstance(db, (list, tuple)):
        if len(db) != 1:
            raise GroundingError(f"ground takes one database, got {len(db)} (split the .db file "
                                 "at '---' and ground each)")
        return db[0]
    return db


def ground_template(ef: ExpandedFormula, template: int, layout: AtomLayout, evidence: np.ndarray,
                    *, simplify: bool = True, mln: MLN | None = None,
                    max_groundings: int | None = None,
                    index: EvidenceIndex | None = None) -> list[FactorGroup]:
    """The factor groups of one expanded formula (see the module docstring).

    ``index`` holds the sparse evidence relations of ``evidence``
    (:class:`~mlnplan.grounding.sparse.EvidenceIndex`; built here when not given). Raises
    :class:`~mlnplan.errors.GroundingTooLargeError` before enumerating when the join leaves more
    than ``max_groundings`` candidate groundings (:mod:`mlnplan.grounding.limits`).
    """
    f = ef.formula
    variables = [v for v, _ in ef.variable_types]
    types = dict(ef.variable_types)
    sizes = {v: len(layout.domains.get(types[v], ())) for v in variables}
    limit = grounding_limit(max_groundings)
    what = _describe(mln, ef)
    filters, known = (), {}
    if simplify:
        joined = join(f, variables, types, sizes, layout, evidence, hard=ef.hard,
                      max_rows=limit, what=what, index=index)
        if joined is not None:
            *joined, filters, known = joined
    else:
        joined = None if any(sizes[v] == 0 for v in variables) else (
            [], np.zeros((1, 0), dtype=np.int64), list(variables))
    if joined is not None:
        cur_vars, cur, rest = joined
        candidates = cur.shape[0] * math.prod(sizes[v] for v in rest)
        check_groundings(candidates, max_groundings=limit, what=what)
    eq_nodes = equality_nodes(f)
    compiled_for: dict[tuple, object] = {}
    parts: dict[tuple, list] = {}
    kept = [0]
    for bindings in binding_chunks(variables, joined, sizes, max_rows=_MAX_ROWS, filters=filters):
        ground_rows(ef, bindings, layout, evidence, eq_nodes, compiled_for, parts, kept,
                    simplify=simplify, mln=mln, max_groundings=limit, what=what, known=known)
    return groups_from_parts(ef, template, compiled_for, parts)


def equality_nodes(f: Formula) -> list:
    """The distinct ``=`` nodes of ``f`` (decided per binding at grounding time)."""
    return list(dict.fromkeys(n for n in f.walk() if isinstance(n, Equals)))


def ground_rows(ef: ExpandedFormula, bindings: np.ndarray, layout: AtomLayout,
                evidence: np.ndarray, eq_nodes, compiled_for: dict, parts: dict, kept: list, *,
                simplify: bool, mln, max_groundings: int, what: str, known=None) -> None:
    """Ground the variable bindings ``bindings`` (rows in ``ef.variable_types`` order) of one
    template: split them by equality pattern, compute the slot ids, drop the decided groundings
    (``simplify``) and append ``(atoms, rows)`` to ``parts[pattern]``. ``compiled_for`` caches
    the specialised formula per pattern; ``kept[0]`` counts the kept atom references;
    ``known`` maps atoms to the evidence value they have in every one of ``bindings``
    (:func:`~mlnplan.grounding.joins.known_values`), which then is not looked up."""
    f = ef.formula
    variables = [v for v, _ in ef.variable_types]
    types = dict(ef.variable_types)
    if eq_nodes:
        eqv = np.stack([_equality_values(e, variables, types, layout, bindings)
                        for e in eq_nodes], axis=1)
        patterns, inverse = np.unique(eqv, axis=0, return_inverse=True)
        inverse = np.asarray(inverse).reshape(-1)
    else:
        patterns = np.zeros((1, 0), dtype=bool)
        inverse = np.zeros(bindings.shape[0], dtype=np.int64)
    for k, pattern in enumerate(patterns):
        key = tuple(bool(v) for v in pattern)
        if key not in compiled_for:
            spec = simplify_constants(_replace_equalities(f, dict(zip(eq_nodes, key))))
            if isinstance(spec, Truth):
                if ef.hard and spec.value < 1.0:
                    raise HardConstraintViolation(
                        f"{_describe(mln, ef)} is false for "
                        "every grounding of this equality pattern")
                compiled_for[key] = None
            else:
                compiled_for[key] = compile_formula(spec)
        compiled = compiled_for[key]
        if compiled is None:
            continue
        selected = bindings if len(patterns) == 1 else bindings[inverse == k]
        n_slots = max(1, len(compiled.slots))
        # a formula with many slots (an expanded EXIST) gets fewer rows per piece, so the
        # slot arrays of one piece stay near _MAX_CELLS entries; with about as many slots as
        # variables they are the size of the bindings, which exist already: one piece
        step = max(1, _MAX_CELLS // n_slots)
        if n_slots <= 2 * max(1, len(variables)):
            step = max(step, selected.shape[0])
        for lo in range(0, selected.shape[0], step):
            rows = selected[lo:lo + step]
            atoms = np.empty((rows.shape[0], len(compiled.slots)), dtype=np.int64)
            for s, atom in enumerate(compiled.slots):
                atoms[:, s] = slot_ids(atom, variables, layout, rows)
            if simplify:
                atoms, rows = _undecided(ef, compiled, atoms, rows, evidence, layout, mln,
                                         known or {})
            if atoms.shape[0]:
                kept[0] += atoms.size
                check_cells(kept[0], max_groundings=max_groundings, what=what)
                parts.setdefault(key, []).append((atoms, rows))


def groups_from_parts(ef: ExpandedFormula, template: int, compiled_for: dict,
                      parts: dict) -> list[FactorGroup]:
    """One :class:`FactorGroup` per equality pattern from the pieces :func:`ground_rows` kept."""
    variables = tuple(v for v, _ in ef.variable_types)
    groups = []
    for key, chunks in parts.items():
        compiled = compiled_for[key]
        if len(chunks) == 1:
            atoms, bindings = chunks[0]
        else:
            atoms = np.concatenate([a for a, _ in chunks])
            bindings = np.concatenate([r for _, r in chunks])
        groups.append(FactorGroup(formula=compiled.formula, compiled=compiled, atoms=atoms,
                                  weight=ef.weight, hard=ef.hard, source=ef.source,
                                  template=template, variables=variables, bindings=bindings))
    return groups


def _undecided(ef, compiled, atoms, rows, evidence, layout, mln, known):
    """Drop the groundings the evidence decides; a decided false hard grounding is an error."""
    if all(a in known for a in compiled.slots):
        # the same evidence on every row: one evaluation decides them all
        ev = np.array([[known[a] for a in compiled.slots]], dtype=float)
    else:
        ev = np.empty(atoms.shape, dtype=float)
        for s, a in enumerate(compiled.slots):
            ev[:, s] = known[a] if a in known else evidence[atoms[:, s]]
    unknown = np.isnan(ev)
    lo, hi = compiled.bounds(np.where(unknown, 0.0, ev), np.where(unknown, 1.0, ev))
    decided = np.broadcast_to(lo == hi, (atoms.shape[0],))
    if ef.hard:
        bad = np.flatnonzero(decided & (lo < 1.0))
        if bad.size:
            raise HardConstraintViolation(
                f"{_describe(mln, ef)}: the evidence violates it: the "
                f"grounding over "
                f"{', '.join(str(layout.atoms[i]) for i in dict.fromkeys(atoms[bad[0]].tolist()))}"
                " is false")
    if not decided.any():
        return atoms, rows
    keep = ~decided
    return np.compress(keep, atoms, axis=0), np.compress(keep, rows, axis=0)


def _describe(mln, ef) -> str:
    """How messages name the formula ``ef`` came from: ``model.mln:12: formula '...'`` (its
    place and text as written, :meth:`~mlnplan.logic.MLN.formula_label`)."""
    if mln is not None and 0 <= ef.source < len(mln.formulas):
        return mln.formula_label(ef.source)
    return f"{'hard ' if ef.hard else ''}formula {str_safe(ef.formula)!r}"


# ----------------------------------------------------------------------------- equalities


def _equality_values(e: Equals, variables, types, layout, bindings) -> np.ndarray:
    def side(t):
        if isinstance(t, Constant):
            return np.full(bindings.shape[0], t.name, dtype=object)
        names = np.array(layout.domains[types[t.name]], dtype=object)
        return names[bindings[:, variables.index(t.name)]]

    return side(e.left) == side(e.right)


def _replace_equalities(f: Formula, values: dict) -> Formula:
    match f:
        case Equals():
            return Truth(1.0 if values[f] else 0.0)
        case Atom() | Truth():
            return f
        case Not(c):
            return Not(_replace_equalities(c, values))
        case And(ops) | Or(ops):
            return type(f)(tuple(_replace_equalities(o, values) for o in ops))
        case Implies(a, c):
            return Implies(_replace_equalities(a, values), _replace_equalities(c, values))
        case Iff(a, b):
            return Iff(_replace_equalities(a, values), _replace_equalities(b, values))
        case _:
            raise GroundingError(f"unexpected {type(f).__name__} in a quantifier-free formula")


def slot_ids(atom: Atom, variables, layout: AtomLayout, rows: np.ndarray) -> np.ndarray:
    pred = layout.mln.predicate(atom.predicate)
    cols = []
    for t, arg in zip(pred.types, atom.args):
        if isinstance(arg, Constant):
            cols.append(np.full(rows.shape[0], layout.constant_index[t][arg.name], dtype=np.int64))
        else:
            cols.append(rows[:, variables.index(arg.name)])
    if not cols:
        return np.full(rows.shape[0], layout.offsets[atom.predicate], dtype=np.int64)
    return layout.ids(atom.predicate, cols)


__all__ = ["ground", "ground_template", "guards", "deciding_relations", "ground_rows",
           "groups_from_parts", "equality_nodes", "binding_chunks", "slot_ids", "cross", "relation", "natural_join",
           "LOGICS"]
