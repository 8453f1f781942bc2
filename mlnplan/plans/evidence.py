"""Evidence for the four parts of the plan model (``kb/household.mln``).

Each builder returns an :class:`Evidence`: ground atoms with values (1.0, or a fuzzy degree),
the domains, and the query predicates. Degrees are taxonomy facts (:mod:`.similarity`) or
shares of the workspace; no builder scores, normalises or ranks anything — the engine does.

Only what is relevant enters (the paper's context reduction): the instruction's words and a
few of their senses, the action cores the verb can evoke, the sheets of the inferred core, the
plan's symbols and the workspace's objects, a thing's closest stored relatives.
"""

from __future__ import annotations

from dataclasses import dataclass

from mlnplan.logic import Database, GroundAtom
from mlnplan.plans.actioncores import cores_named

UNKNOWN_CORE = "Unknown"
NO_SHEET = "NoSheet"
UNSEEN = "Unseen"
TASK = "Task"
QUERY = "Sought"
#: Roles never bound to workspace objects (quantities and the verb itself).
ABSTRACT_ROLES = frozenset({"action_verb", "amount", "unit", "temperature_unit",
                            "temperature_setting"})
#: Opposite states: a required property clashes with its opposite on the object.
OPPOSITES = {"empty": "full", "full": "empty", "open": "closed", "closed": "open",
             "clean": "dirty", "dirty": "clean", "hot": "cold", "cold": "hot",
             "on": "off", "off": "on", "wet": "dry", "dry": "wet", "used": "clean"}
MAX_SENSES = 6
NEAREST = 3


@dataclass(frozen=True)
class Evidence:
    """Atoms (with values), domains and queries for one inference call."""

    atoms: tuple[tuple[GroundAtom, float], ...]
    domains: tuple[tuple[str, tuple[str, ...]], ...]
    queries: tuple[str, ...]

    def database(self) -> Database:
        return Database(evidence=self.atoms, domains=self.domains)


def _add(atoms: dict, pred: str, args, value: float = 1.0) -> None:
    if value > 0.0:
        atoms[GroundAtom(pred, tuple(args))] = float(min(1.0, value))


def candidate_senses(tx, lemma: str, pos: str, seen: set[str], *, limit=MAX_SENSES, extra=()):
    """The first ``limit`` WordNet senses of ``lemma``, every other sense of it the sheets use,
    and ``extra`` senses the sheets give the word (:meth:`KnowledgeBase.word_senses`), which
    count as the word's last senses."""
    senses = [s.name for s in tx.senses(lemma, pos=pos)]
    senses += [s for s in sorted(extra) if s not in senses]
    keep = senses[:limit] + [s for s in senses[limit:] if s in seen]
    return senses, keep


# -- A. senses and action core -------------------------------------------------------------
def frame_evidence(verb, args, kb, sim, *, cores=None) -> tuple[Evidence, dict]:
    """Evidence for the senses and the action core of one action.

    ``verb`` is ``(constant, lemma)``; ``args`` a list of ``(constant, lemma)`` noun tokens.
    Returns the evidence and ``{constant: candidate senses}``.
    """
    tx = sim.tx
    atoms: dict = {}
    seen = {f.role("action_verb").sense for f in kb.all_frames if f.role("action_verb")}
    seen_nouns = {filler.sense for f in kb.all_frames for _, filler in f.objects}
    candidates: dict[str, list[str]] = {}
    vconst, vlemma = verb
    all_v, keep_v = candidate_senses(tx, vlemma, "v", seen)
    candidates[vconst] = keep_v
    # the cores a verb sense names are candidates even when no sheet uses them (the core
    # definitions know them): the -ing form of the instruction's verb ("flip": Flipping) or
    # of the sense's head word ("make" as cook.v.02: Cooking) is the core's name; the
    # sense's other lemmas do not count ("switch off" as switch_off.v.01, whose lemmas
    # include "cut", is no Cutting)
    named = {s: cores_named((vlemma, tx.sense(s).lemmas[0]), kb.cores) for s in keep_v}
    if cores is None:
        cores = tuple(kb.known_cores)
        cores += tuple(c for c in kb.cores if c not in cores
                       and any(c in n for n in named.values()))
    cores = tuple(cores)
    for k, s in enumerate(keep_v):
        _add(atoms, "verb_can_mean", (vconst, s))
        _add(atoms, "verb_frequent", (vconst, s), 1.0 / (1 + all_v.index(s)))
        if s in seen:
            _add(atoms, "verb_seen", (vconst, s))
        # a verb's antonym is close in the taxonomy ("switch on" and "switch off" are
        # siblings) but means the opposite: it evokes nothing
        opposite = set(tx.antonyms(s))
        for c in cores:
            _add(atoms, "evokes", (s, c),
                 sim.best(s, [v for v in kb.verb_senses.get(c, ()) if v not in opposite]))
            if c in named[s]:
                _add(atoms, "names", (s, c))
    extra = kb.word_senses(sim)
    # the objects of the howto titles whose core the verb can evoke (a sense of the verb is
    # one seen with that core): what a known procedure for this verb is about
    titles = [t for c in cores if set(keep_v) & set(kb.verb_senses.get(c, ()))
              for t in kb.title_senses.get(c, ())]
    for aconst, alemma in args:
        all_n, keep_n = candidate_senses(tx, alemma, "n", seen_nouns,
                                         extra=extra.get(alemma, ()))
        if not keep_n:
            continue
        candidates[aconst] = keep_n
        _add(atoms, "is_arg", (vconst, aconst))
        for s in keep_n:
            _add(atoms, "can_mean", (aconst, s))
            _add(atoms, "frequent", (aconst, s), 1.0 / (1 + all_n.index(s)))
            if s in seen_nouns:
                _add(atoms, "seen_sense", (aconst, s))
            if any(sim.is_a(s, t) for t in titles):
                _add(atoms, "titled", (aconst, s))
            for c in cores:
                _add(atoms, "suits", (s, c), sim.best(s, kb.fillers.get(c, ())))
    senses = tuple(dict.fromkeys(s for v in candidates.values() for s in v))
    domains = (("verb", (vconst,)), ("word", tuple(c for c in candidates if c != vconst)),
               ("sense", senses), ("core", cores + (UNKNOWN_CORE,)))
    return (Evidence(tuple(atoms.items()), domains, ("has_sense", "verb_sense", "action_core")),
            candidates)


# -- B. which sheet ---------------------------------------------------------------------------
def needed_concepts(sheet) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """(concept, properties) of every object the sheet's steps need, in order, once each."""
    out = []
    for f in sheet.frames:
        for role, filler in f.objects:
            if role not in ABSTRACT_ROLES:
                out.append((filler.sense, filler.properties))
    return tuple(dict.fromkeys(out))


def available(concept: str, world, sim) -> bool:
    """The workspace shows an object of ``concept`` or of a kind of it."""
    return any(sim.is_a(o.type, concept) for o in world.objects)


def sheet_evidence(task_senses, candidates, world, sim, *, abstract=(),
                   findable=None, lead=None) -> Evidence:
    """Evidence for choosing among ``candidates`` (``(index, Sheet)`` pairs).

    ``task_senses`` are the senses of the instruction's objects; ``lead`` the sense of the one
    it acts on (its direct object), if any: a title that does not cover it
    (``lead_unmatched``) is about something else ("Set the table." for "Put the apple on the
    table."). ``findable`` maps a concept
    not in view to the probability (from part D, the engine's) that it is kept in a storage
    place the workspace shows; ``findable(h)`` is the sum of those probabilities over the
    sheet's objects not in view, as a share of its objects (``misfit`` counts them whole).
    """
    atoms: dict = {}
    names = []
    for index, sheet in candidates:
        h = f"h{index}"
        names.append(h)
        title_objs = [f.sense for _, f in sheet.frame.objects]
        if title_objs:
            isa = [1.0 if any(sim.is_a(s, t) for s in task_senses) else 0.0 for t in title_objs]
            like = [sim.best(t, task_senses) for t in title_objs]
            _add(atoms, "title_is_a", (h,), sum(isa) / len(isa))
            _add(atoms, "title_like", (h,), sum(like) / len(like))
        if task_senses:
            covered = [any(sim.is_a(s, t) for t in title_objs) for s in task_senses]
            _add(atoms, "unmatched", (h,), 1.0 - sum(covered) / len(covered))
        if lead is not None and not any(sim.is_a(lead, t) for t in title_objs):
            _add(atoms, "lead_unmatched", (h,))
        if world is not None:
            needs = [c for c, _ in needed_concepts(sheet)
                     if not any(sim.is_a(c, a) for a in abstract)]
            if needs:
                lacking = [c for c in needs if not available(c, world, sim)]
                _add(atoms, "misfit", (h,), len(lacking) / len(needs))
                found = sum((findable or {}).get(c, 0.0) for c in lacking)
                _add(atoms, "findable", (h,), found / len(needs))
    _add(atoms, "no_sheet", (NO_SHEET,))
    domains = (("task", (TASK,)), ("sheet", tuple(names) + (NO_SHEET,)))
    return Evidence(tuple(atoms.items()), domains, ("achieved_by",))


# -- C. grounding symbols in the workspace ----------------------------------------------------
def grounding_evidence(symbols, world, sim, *, mentioned=()) -> Evidence:
    """Evidence for binding ``symbols`` (``(name, concept, properties)``) to workspace objects.

    ``mentioned`` are the senses the instruction names besides its main objects ("strawberry").
    """
    atoms: dict = {}
    objects = [o for o in world.objects if o.id != UNSEEN]
    for name, concept, props in symbols:
        if any(sim.is_a(concept, a) for a in world.absent):
            _add(atoms, "absent_here", (name,))
        parents = set(sim.tx.hypernyms(concept))
        for o in objects:
            if sim.is_a(o.type, concept):
                _add(atoms, "kind_of", (name, o.id))
            elif sim.is_a(concept, o.type):
                _add(atoms, "broader", (name, o.id), sim.degree(o.type, concept))
            elif parents & set(sim.tx.hypernyms(o.type)):
                _add(atoms, "sibling", (name, o.id))
            _add(atoms, "resembles", (name, o.id), sim.degree(o.type, concept))
            if props:
                have = sum(1 for p in props if p in o.properties)
                clash = sum(1 for p in props if OPPOSITES.get(p) in o.properties)
                _add(atoms, "props_match", (name, o.id), have / len(props))
                _add(atoms, "props_clash", (name, o.id), clash / len(props))
            if any(sim.is_a(o.type, m) or sim.is_a(m, o.type) for m in mentioned):
                _add(atoms, "asked_for", (name, o.id), sim.degree(o.type, concept))
    if not world.closed_world:
        _add(atoms, "unseen", (UNSEEN,))
    domains = (("symbol", tuple(n for n, _, _ in symbols)),
               ("object", tuple(o.id for o in objects) + ((UNSEEN,) if not world.closed_world else ())))
    return Evidence(tuple(atoms.items()), domains, ("grounds",))


# -- D. where to look -------------------------------------------------------------------------
def location_evidence(thing: str, kb, sim, *, excluded=(), nearest=NEAREST):
    """Evidence for where ``thing`` (a synset) is kept, from the storage facts.

    ``excluded`` places are known not to hold it. Returns the evidence, the place list and
    the closest stored relatives ``(item, place, degree)``.
    """
    atoms: dict = {}
    facts = kb.storage
    places = kb.places
    pid = {p: f"p{k}" for k, p in enumerate(places)}
    items: dict[str, str] = {}
    scored = []
    for thing2, place in facts:
        i = items.setdefault(thing2, f"i{len(items)}")
        _add(atoms, "stored_in", (i, pid[place]))
        scored.append((sim.degree(thing, thing2), thing2, place))
    for d, thing2, _ in scored:
        _add(atoms, "akin", (QUERY, items[thing2]), d)
    ranked = sorted(scored, key=lambda t: (-t[0], t[1]))
    if ranked:
        cut = ranked[min(nearest, len(ranked)) - 1][0]
        for d, thing2, _ in ranked:
            if d >= cut and d > 0:
                _add(atoms, "nearest", (QUERY, items[thing2]))
    best: dict[str, float] = {}
    for d, _, place in scored:
        best[place] = max(best.get(place, 0.0), d)
    for place, d in best.items():
        _add(atoms, "closest_at", (QUERY, pid[place]), d)
    if ranked and ranked[0][0] > 0:
        for d, _, place in ranked:
            if d == ranked[0][0]:
                _add(atoms, "first_at", (QUERY, pid[place]))
    for p in excluded:
        if p in pid:
            atoms[GroundAtom("located_in", (QUERY, pid[p]))] = 0.0
    domains = (("query", (QUERY,)), ("item", tuple(items.values())),
               ("place", tuple(pid.values())))
    relatives = tuple((t, p, d) for d, t, p in ranked[:nearest])
    return Evidence(tuple(atoms.items()), domains, ("located_in",)), places, relatives


# -- E. which role each object fills ------------------------------------------------------------
NO_ROLE = "NoRole"


def lead_role(spec) -> str | None:
    """The first object role of an action core's definition (``obj_to_be_put`` of Putting,
    ``obj_to_be_cleared`` of Clearing): what a direct object most often fills, the only role
    evidence for a core no sheet uses yet, and what a plan of the core cannot do without."""
    return next((r for r in (spec.roles if spec else ()) if r not in ABSTRACT_ROLES), None)


def role_evidence(core, words, kb, sim, relations) -> Evidence:
    """Evidence for labelling the objects of one action with ``core``'s roles.

    ``words`` are ``(constant, sense, relation)`` triples (relation ``"dobj"`` or a
    preposition, from the parse); ``relations`` is :func:`role_relations` of the knowledge
    base: ``{(core, role): {relation: count}}``.
    """
    atoms: dict = {}
    spec = kb.cores.get(core)
    roles = [r for r in (spec.roles if spec else ()) if r != "action_verb"]
    first: dict[str, str] = {}
    for rel in {r for _, _, r in words}:
        counts = [(relations.get((core, r), {}).get(rel, 0), r) for r in roles]
        best = max(counts, key=lambda t: (t[0], -roles.index(t[1])), default=(0, None))
        if best[0] > 0:
            first[rel] = best[1]
    lead = lead_role(spec)
    # a core no sheet uses yet ("Clear the table." once its sheet is deleted) has no role
    # statistics: its definition's first object role is then all there is to go by
    if lead is not None and not any(relations.get((core, r)) for r in roles):
        _add(atoms, "untaught", (lead,))
    for const, sense, rel in words:
        if rel == "dobj" and lead is not None:
            _add(atoms, "lead_role", (const, lead))
        for r in roles:
            _add(atoms, "role_like", (const, r), sim.best(sense, kb.role_fillers.get((core, r), ())))
            if relations.get((core, r), {}).get(rel, 0):
                _add(atoms, "rel_seen", (const, r))
            if first.get(rel) == r:
                _add(atoms, "rel_first", (const, r))
    _add(atoms, "no_role", (NO_ROLE,))
    domains = (("word", tuple(c for c, _, _ in words)), ("role", tuple(roles) + (NO_ROLE,)))
    return Evidence(tuple(atoms.items()), domains, ("action_role",))


def argument_relations(parsed, action) -> dict[str, str]:
    """``{noun constant: relation}``: ``"dobj"`` for direct objects (and their partitives:
    "a cup of milk"), the preposition for prepositional ones ("into")."""
    out: dict[str, str] = {}

    def visit(np, rel):
        t = parsed.token(np.referent)
        out.setdefault(t.constant, rel)
        if np.partitive is not None and np.partitive.referent != np.referent:
            visit(np.partitive, rel)

    for np in action.objects:
        visit(np, "dobj")
    for r in action.roles:
        for np in r.objects:
            visit(np, r.preposition or "prep")
    return out
