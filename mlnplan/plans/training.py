"""Learning the plan model's weights from the instruction sheets (``make kb``).

Training databases are built from the sheets themselves, one part of ``kb/household.mln`` at
a time, and the weights are fitted by the engine's own pseudo-likelihood learner
(:func:`mlnplan.api.learn`, conditional on the query predicates). Every database's features
are computed *without* the sheet (or fact) it is about, so the weights learn how much a
feature computed from *other* sheets is worth:

* **A** (senses and core): every annotated frame whose sentence our parser reads; the truth is
  the frame's action core and its verb and object senses. Also, once per (core, verb sense),
  the same sentence with *every* sheet using that core left out: the truth is ``Unknown``
  (what the model must say of a verb no sheet knows), which learns the ``Unknown`` weight,
  unless a sense of the verb names the core (``names``: "flip" and Flipping), which keeps it
  a candidate known from the core definitions alone, and then the truth stays the core;
* **B** (procedure): every howto's title as an instruction, once with its sheet among the
  candidates (truth: that sheet), once more with one of its needed objects (seeded) not in
  view but the place a storage fact keeps it in (if any) in view (truth: still that sheet —
  the robot's view is partial, the object is looked for), and once without it and its
  duplicates (truth: ``NoSheet``, unless another title covers it). ``findable`` reads part
  D's answers, so part D is learned first (:func:`part_databases`);
* **C** (grounding): every object a howto needs, in generated workspaces: its own type, a kind
  of it, a sibling when the concept is known to be absent, two objects that differ in a required state,
  two kinds of it of which the instruction names one (``asked_for``), its direct hypernym
  (perceived under a broader type: "the box" for the carton; truth: that object) or a
  hypernym four levels up (truth: ``Unseen``), a sibling (a type
  sharing a direct hypernym) while the concept is not known to be absent (truth: ``Unseen``,
  look for the real thing first), or nothing like it (truth: ``Unseen``, also when the concept
  is known to be absent); each with four unrelated distractors;
* **D** (location): every storage fact, left out of the facts that predict it;
* **E** (roles): every annotated sentence whose parse names a filler of its frame; each noun's
  truth is the role of the filler it names, or ``NoRole`` (:mod:`.roles`).

**The parts are learned separately.** Each part's formulas mention only that part's query
predicate and each training database holds evidence of one part only, so the (conditional)
pseudo-log-likelihood is a sum of one term per part, each in its own weights, and the zero-mean
Gaussian prior is a sum over weights too: the joint optimum *is* the per-part optima.
Learning them apart is the same model, and it lets the leave-one-sheet-out evaluation relearn
only the parts whose training databases the held-out sheet changes (:func:`learn_weights`,
:func:`part_digest`). Random choices (distractors, hyponyms) are seeded per database from the
sheet's source and the concept, not from a shared stream, so leaving a sheet out changes only
the databases that involved it.

The result is deterministic for a seed: ``make kb`` rewrites ``kb/household.learned.mln`` bit
for bit, and its header records :func:`part_digest` of every part's training databases, which
``tests/test_plans_learned.py`` checks against the sheets without relearning.
"""

from __future__ import annotations

import hashlib
import random

from mlnplan.logic import Database, GroundAtom
from mlnplan.plans import evidence as ev
from mlnplan.plans.world import World, WorldObject

_PARSES: dict = {}   # sentence -> parse (or None), shared by leave-one-out runs
#: The parts of the model and their query predicates.
PARTS = {"A": ("has_sense", "verb_sense", "action_core"), "B": ("achieved_by",),
         "C": ("grounds",), "D": ("located_in",), "E": ("action_role",)}
QUERIES = tuple(q for qs in PARTS.values() for q in qs)
PRIOR_STDEV = 4.0
DISTRACTORS = 4


def _db(evidence, truth) -> Database:
    atoms = dict(evidence.atoms)
    for atom in truth:
        atoms[atom] = 1.0
    return Database(evidence=tuple(atoms.items()), domains=evidence.domains)


def _rng(seed, *key) -> random.Random:
    """A generator seeded by ``seed`` and ``key`` alone (str seeds hash with SHA-512, stable
    across processes and PYTHONHASHSEED)."""
    return random.Random("\0".join([str(seed), *map(str, key)]))


def _pick(seed, key, pool, k):
    """``k`` items of ``pool`` chosen by a per-item hash of (seed, key, item): removing an item
    from the pool changes the choice only where that item was chosen."""
    def h(c):
        return hashlib.sha256(f"{seed}\0{key}\0{c}".encode()).digest()

    return sorted(pool, key=h)[:k]


# -- A ----------------------------------------------------------------------------------------
def _parse(sentence):
    from mlnplan.errors import MLNSyntaxError
    from mlnplan.language.instructions import parse_instruction

    if sentence not in _PARSES:
        try:
            _PARSES[sentence] = parse_instruction(sentence)
        except MLNSyntaxError:
            _PARSES[sentence] = None
    return _PARSES[sentence]


def _frame_case(sentence, frame, held_out, sim, *, unknown=False):
    """The part-A database of one (sentence, frame), features from ``held_out``; ``None``
    when our parse does not align with the frame."""
    from mlnplan.plans.planner import _noun_tokens

    tx = sim.tx
    verb = frame.role("action_verb")
    parsed = _parse(sentence)
    if verb is None or parsed is None:
        return None
    for action in parsed.actions:
        token = parsed.token(action.verb)
        lemma = action.lemma if tx.senses(action.lemma, pos="v") else token.lemma
        if verb.sense not in [s.name for s in tx.senses(lemma, pos="v")]:
            continue
        args, _ = _noun_tokens(parsed, action)
        evidence, cands = ev.frame_evidence((token.constant, lemma), args, held_out, sim)
        if verb.sense not in cands[token.constant]:
            return None
        core = frame.core
        if unknown and frame.core not in dict(evidence.domains)["core"]:
            # no sheet uses the core any more, and no sense of the verb names it
            core = ev.UNKNOWN_CORE
        truth = [GroundAtom("action_core", (token.constant, core)),
                 GroundAtom("verb_sense", (token.constant, verb.sense))]
        fillers = [f.sense for _, f in frame.objects]
        for const, _ in args:
            if const not in cands:
                continue
            hit = next((s for s in cands[const] if s in fillers), None)
            truth.append(GroundAtom("has_sense", (const, hit or cands[const][0])))
        return _db(evidence, truth)
    return None


def frame_databases(kb, sim, *, skip=()) -> list[Database]:
    """Part A training worlds, one per frame that our parse can align with, plus one
    ``Unknown`` case per (core, verb sense) with every sheet of that core left out."""
    dbs = []
    unknown_done = set()
    for si, sheet in enumerate(kb.sheets):
        if si in skip or sheet.source.startswith("mlnplan storage"):
            continue
        held_out = kb.without([si])
        pairs = [(sheet.title, sheet.frame)] + [(st.sentence, f) for st in sheet.steps
                                               for f in st.frames]
        for sentence, frame in pairs:
            db = _frame_case(sentence, frame, held_out, sim)
            if db is None:
                continue
            dbs.append(db)
            key = (frame.core, frame.role("action_verb").sense)
            if key in unknown_done:
                continue
            unknown_done.add(key)
            without_core = kb.without([i for i, s in enumerate(kb.sheets)
                                       if any(f.core == frame.core for f in (s.frame,) + s.frames)])
            if without_core.known_cores:
                db = _frame_case(sentence, frame, without_core, sim, unknown=True)
                if db is not None:
                    dbs.append(db)
    return dbs


# -- B ----------------------------------------------------------------------------------------
def sheet_databases(kb, sim, *, skip=(), seed=0, locator=None) -> list[Database]:
    """Part B training worlds (candidates renumbered in order, so the databases do not depend
    on the sheets' positions in the knowledge base). ``locator`` is the plan model with part
    D's weights, which says how likely an object not in view is kept in a place in view
    (``misfit``, :func:`mlnplan.plans.planner.kept_in_view`); ``None``: nothing counts as
    findable."""
    from mlnplan.plans.planner import frame_lead, kept_in_view

    facts = kb.without(skip)
    dbs = []

    def evidence(senses, cands, world, lead):
        findable = {}
        if locator is not None:
            needs = [c for _, s in cands for c, _ in ev.needed_concepts(s)]
            findable = kept_in_view(needs, world, kb=facts, sim=sim, mln=locator)
        return ev.sheet_evidence(senses, cands, world, sim, findable=findable, lead=lead)

    for hi, sheet in enumerate(kb.sheets):
        if hi in skip or not sheet.steps:
            continue
        senses = [f.sense for _, f in sheet.frame.objects]
        if not senses:
            continue
        needs = [c for c, _ in ev.needed_concepts(sheet)]
        world = World(tuple(WorldObject(f"o{k}", c) for k, c in enumerate(needs)))
        core = sheet.frame.core
        cands = [(i, s) for i, s in enumerate(kb.sheets) if s.steps and s.frame.core == core
                 and i not in skip]
        pos = {i: k for k, (i, _) in enumerate(cands)}
        lead = frame_lead(sheet.frame, kb)  # the title's: what the instruction acts on
        e = evidence(senses, [(pos[i], s) for i, s in cands], world, lead)
        dbs.append(_db(e, [GroundAtom("achieved_by", (ev.TASK, f"h{pos[hi]}"))]))
        if needs:
            # the robot's view is partial: one needed object (seeded) is not in view, and the
            # procedure is still the one that achieves the task (the object is looked for)
            gone = _pick(seed, f"B\0{sheet.source}\0{sheet.title}", sorted(set(needs)), 1)[0]
            partial = World(tuple(o for o in world.objects if o.type != gone))
            kept = [p for t, p in facts.storage if t == gone]
            if kept and not ev.available(kept[0], partial, sim):
                # ... and what it does show may be where the object is kept
                partial = partial.with_object(WorldObject("place", kept[0]))
            e3 = evidence(senses, [(pos[i], s) for i, s in cands], partial, lead)
            dbs.append(_db(e3, [GroundAtom("achieved_by", (ev.TASK, f"h{pos[hi]}"))]))
        same = {i for i, s in cands if s.frame == sheet.frame}
        rest = [(k, s) for k, (i, s) in enumerate(c for c in cands if c[0] not in same)]
        e2 = evidence(senses, rest, world, lead)
        values = dict(e2.atoms)
        covered = any(values.get(GroundAtom("title_is_a", (f"h{k}",)), 0) >= 1.0 and
                      values.get(GroundAtom("unmatched", (f"h{k}",)), 0) == 0 for k, _ in rest)
        if not covered:
            dbs.append(_db(e2, [GroundAtom("achieved_by", (ev.TASK, ev.NO_SHEET))]))
        # the sheet's executable steps are instructions too ("Place the plates on the table.")
        # that no sheet refines: the robot does them as they are, unless a sheet's title states
        # exactly that task
        for step in sheet.steps:
            for frame in step.frames:
                spec = kb.cores.get(frame.core)
                fsenses = [f.sense for r, f in frame.objects if r not in ev.ABSTRACT_ROLES]
                if spec is None or not spec.executable or not fsenses:
                    continue
                scands = [(i, s) for i, s in enumerate(kb.sheets) if s.steps and s.frame.core == frame.core
                          and i not in skip]
                if not scands or any(s.frame == frame for _, s in scands):
                    continue
                e4 = evidence(fsenses, [(k, s) for k, (_, s) in enumerate(scands)], world,
                              frame_lead(frame, kb))
                dbs.append(_db(e4, [GroundAtom("achieved_by", (ev.TASK, ev.NO_SHEET))]))
    return dbs


# -- C ----------------------------------------------------------------------------------------
def _siblings(tx, concept):
    out = []
    for p in tx.hypernyms(concept):
        out.extend(sorted(h for h in tx.hyponyms(p) if h != concept))
    return out


def grounding_databases(kb, sim, *, skip=(), seed=0) -> list[Database]:
    """Part C training worlds (see the module notes)."""
    from mlnplan.plans.world import DEFAULT_ABSTRACTIONS

    tx = sim.tx
    pool = sorted({c for i, s in enumerate(kb.sheets) if i not in skip
                   for c, _ in ev.needed_concepts(s)})
    dbs = []
    for hi, sheet in enumerate(kb.sheets):
        if hi in skip or not sheet.steps:
            continue
        for concept, props in ev.needed_concepts(sheet):
            if any(sim.is_a(concept, a) for a in DEFAULT_ABSTRACTIONS):
                continue
            key = f"{sheet.source}\0{concept}"
            rng = _rng(seed, key)
            parents = set(tx.hypernyms(concept))
            # distractors are unrelated: neither kinds of each other nor siblings (a sibling
            # would be a fair substitute, and the cases below say when one is taken)
            others = [c for c in pool if c != concept and not sim.is_a(c, concept)
                      and not sim.is_a(concept, c) and not parents & set(tx.hypernyms(c))]
            distract = tuple(WorldObject(f"d{k}", c)
                             for k, c in enumerate(_pick(seed, key, others, DISTRACTORS)))
            sym = [("x0", concept, props)]

            def add(objects, truth, absent=(), mentioned=()):
                w = World(distract + tuple(objects), absent=tuple(absent))
                e = ev.grounding_evidence(sym, w, sim, mentioned=mentioned)
                dbs.append(_db(e, [GroundAtom("grounds", ("x0", truth))]))

            add([WorldObject("t", concept, props)], "t")
            hypos = sorted(tx.hyponyms(concept))
            if hypos:
                add([WorldObject("t", rng.choice(hypos), props)], "t")
            if len(hypos) >= 2:
                a, b = rng.sample(hypos, 2)
                add([WorldObject("t", a, props), WorldObject("u", b, props)], "t", mentioned=(a,))
            ups = sorted(tx.hypernyms(concept))
            if ups:     # seen under a broader type ("the box" for the carton): it is the one
                add([WorldObject("t", rng.choice(ups), props)], "t")
                path = max(tx.hypernym_paths(concept), key=len)
                if len(path) > 5:   # under a far broader type ("an artifact"): look further
                    add([WorldObject("t", path[-5], props)], ev.UNSEEN)
            sibs = _siblings(tx, concept)
            if sibs:
                sib = WorldObject("t", rng.choice(sibs), props)
                add([sib], "t", absent=(concept,))     # known absent: the sibling substitutes
                add([sib], ev.UNSEEN)                  # maybe elsewhere: look for it first
            add([], ev.UNSEEN)
            if distract:
                add([], ev.UNSEEN, absent=(concept,))
            for p in props:
                opp = ev.OPPOSITES.get(p)
                if opp:
                    add([WorldObject("t", concept, (p,)), WorldObject("u", concept, (opp,))], "t")
    return dbs


# -- D ----------------------------------------------------------------------------------------
def location_databases(kb, sim, *, skip=()) -> list[Database]:
    """Part D training worlds: each storage fact predicted from the others."""
    dbs = []
    for thing, place in kb.storage:
        rest = [i for i, s in enumerate(kb.sheets) if i not in skip and not
                any(f.core == "Storing" and f.role("obj_to_be_stored") and
                    f.role("obj_to_be_stored").sense == thing for f in (s.frame,) + s.frames)]
        held = kb.without([i for i in range(len(kb.sheets)) if i not in rest])
        if place not in held.places:
            continue
        e, places, _ = ev.location_evidence(thing, held, sim)
        dbs.append(_db(e, [GroundAtom("located_in", (ev.QUERY, f"p{places.index(place)}"))]))
    return dbs


# -- E ----------------------------------------------------------------------------------------
def role_databases(kb, sim, *, skip=()) -> list[Database]:
    """Part E training worlds: every annotated (sentence, frame) whose parse names at least one
    filler; each noun's truth is the role of the filler it names, or ``NoRole``; statistics
    and fillers from the other sheets."""
    from mlnplan.plans.knowledge import _sheet_word_senses
    from mlnplan.plans.roles import align, role_relations, token_senses

    tx = sim.tx
    dbs = []
    for si, sheet in enumerate(kb.sheets):
        if si in skip or sheet.source.startswith("mlnplan storage"):
            continue
        held_out = kb.without([si])
        relations = role_relations(held_out, sim)
        extra = _sheet_word_senses(sheet, sim)
        pairs = [(sheet.title, sheet.frame)] + [(st.sentence, f) for st in sheet.steps
                                               for f in st.frames]
        for sentence, frame in pairs:
            parsed = _parse(sentence)
            if parsed is None or frame.core not in kb.cores or not frame.objects:
                continue
            for action in parsed.actions:
                roles = align(parsed, action, frame, sim, extra)
                if not roles:
                    continue
                rels = ev.argument_relations(parsed, action)
                fill = {r: f.sense for r, f in frame.objects}
                words = []
                for const, rel in rels.items():
                    lemma = next(t.lemma for t in parsed.tokens if t.constant == const)
                    cands = token_senses(tx, lemma, extra.get(lemma, ()))
                    if cands:
                        words.append((const, fill[roles[const]] if const in roles else cands[0],
                                      rel))
                e = ev.role_evidence(frame.core, words, held_out, sim, relations)
                truth = [GroundAtom("action_role", (c, roles.get(c, ev.NO_ROLE)))
                         for c, _, _ in words]
                dbs.append(_db(e, truth))
                break
    return dbs


def part_databases(kb, sim, *, skip=(), seed=0, mln=None, cache=None,
                   locator=None) -> dict[str, list[Database]]:
    """``{part: training databases}`` without the sheets at indices ``skip``.

    Part B's evidence reads part D's answers (how likely a thing not in view is kept in a
    place in view), so part D is learned first, from its own databases (``mln``: the model to
    learn in, default the hand-weighted one; ``cache`` as in :func:`learn_plan_model`), unless
    ``locator``, a model with part D's weights, is given (the freshness test passes the
    learned file, so B's digest does not depend on how this machine's floats round).
    """
    from mlnplan.plans.model import plan_model

    mln = mln if mln is not None else plan_model(learned=False)
    located = location_databases(kb, sim, skip=skip)
    if locator is None:
        locator = combine(mln, _learned(mln, located, "D", cache))
    return {"A": frame_databases(kb, sim, skip=skip),
            "B": sheet_databases(kb, sim, skip=skip, seed=seed, locator=locator),
            "C": grounding_databases(kb, sim, skip=skip, seed=seed),
            "D": located,
            "E": role_databases(kb, sim, skip=skip)}


def training_databases(kb, sim, *, skip=(), seed=0) -> list[Database]:
    """Every part's training worlds, without the sheets at indices ``skip``."""
    return [db for dbs in part_databases(kb, sim, skip=skip, seed=seed).values() for db in dbs]


def part_digest(dbs) -> str:
    """A stable SHA-256 (first 16 hex digits) of a list of training databases: equal digests,
    equal training data (atoms with their values, in order, and domains)."""
    h = hashlib.sha256()
    for db in dbs:
        for atom, value in db.evidence:
            h.update(f"{atom.predicate}({','.join(atom.args)})={value!r};".encode())
        for name, values in db.domains:
            h.update(f"{name}={','.join(values)};".encode())
        h.update(b"\n")
    return h.hexdigest()[:16]


# -- learning -----------------------------------------------------------------------------------
def part_of(formula) -> str | None:
    """The part whose query predicate ``formula`` mentions (``None`` for hard formulas'
    evidence-only predicates)."""
    names = {a.predicate for a in formula.atoms()}
    for part, queries in PARTS.items():
        if names & set(queries):
            return part
    return None


def learn_weights(mln, dbs, part: str) -> dict[int, float]:
    """``{formula index: weight}`` of ``part``'s soft formulas learned from ``dbs`` (that
    part's training databases) by the engine's PLL."""
    from mlnplan.api import learn

    learned = learn(mln, dbs, method="pll", queries=QUERIES, prior_stdev=PRIOR_STDEV)
    if len(learned.formulas) != len(mln.formulas):
        raise ValueError("the plan model must not use +templates (formulas must map 1:1)")
    return {k: wf.weight for k, wf in enumerate(learned.formulas)
            if not wf.hard and part_of(wf.formula) == part}


def combine(mln, weights: dict[int, float]):
    """``mln`` with the weights ``{formula index: weight}`` put in."""
    soft = [weights.get(k, wf.weight) for k, wf in enumerate(mln.formulas) if not wf.hard]
    return mln.with_weights(soft)


def learn_plan_model(kb=None, *, skip=(), seed=0, sim=None, mln=None, cache=None):
    """The plan model with weights learned from ``kb``'s sheets (minus ``skip``).

    Returns ``(MLN, number of training databases)``. ``cache`` (a dict) maps
    ``(part, digest)`` to learned weights: a part whose training databases are the same as
    in an earlier call is not relearned (the result is the same: same data, same learner).
    """
    from mlnplan.plans.model import plan_model

    if kb is None:
        from mlnplan.plans.knowledge import default_kb

        kb = default_kb()
    if sim is None:
        from mlnplan.plans.similarity import default_similarity

        sim = default_similarity()
    mln = mln if mln is not None else plan_model(learned=False)
    cache = {} if cache is None else cache
    parts = part_databases(kb, sim, skip=skip, seed=seed, mln=mln, cache=cache)
    weights: dict[int, float] = {}
    for part, dbs in parts.items():
        weights.update(_learned(mln, dbs, part, cache))
    return combine(mln, weights), sum(len(d) for d in parts.values())


def _learned(mln, dbs, part, cache) -> dict[int, float]:
    """:func:`learn_weights`, through ``cache`` (``(part, digest)`` -> weights) when given."""
    if cache is None:
        return learn_weights(mln, dbs, part)
    key = (part, part_digest(dbs))
    if key not in cache:
        cache[key] = learn_weights(mln, dbs, part)
    return cache[key]


def header(seed: int, parts: dict[str, list]) -> str:
    """The first line of ``kb/household.learned.mln``: provenance and the parts' digests."""
    digests = " ".join(f"{p}={part_digest(d)}/{len(d)}" for p, d in parts.items())
    n = sum(len(d) for d in parts.values())
    return (f"// Learned by `make kb` (mlnplan.plans.training, seed {seed}) from corpora/howtos: "
            f"{n} training databases, pseudo-likelihood of the query predicates, part by part, "
            f"Gaussian prior stdev {PRIOR_STDEV}. Do not edit: edit kb/household.mln and run "
            f"`make kb`.\n// training data: {digests}\n")


def main(argv=None) -> int:  # pragma: no cover - `make kb`
    import argparse
    import sys

    from mlnplan.api import format_mln
    from mlnplan.fileio import write_text_atomically
    from mlnplan.plans.knowledge import default_kb
    from mlnplan.plans.model import plan_model
    from mlnplan.plans.similarity import default_similarity

    ap = argparse.ArgumentParser(description="learn kb/household.learned.mln from the sheets")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    kb, sim, mln = default_kb(), default_similarity(), plan_model(learned=False)
    cache: dict = {}
    parts = part_databases(kb, sim, seed=args.seed, mln=mln, cache=cache)
    weights: dict[int, float] = {}
    for part, dbs in parts.items():
        weights.update(_learned(mln, dbs, part, cache))
    write_text_atomically(args.out, header(args.seed, parts) + format_mln(combine(mln, weights)))
    print(f"wrote {args.out} ({sum(len(d) for d in parts.values())} training databases)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
