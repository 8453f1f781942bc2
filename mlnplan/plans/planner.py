"""Plan inference: instruction -> parse -> action core and senses -> sheet -> steps -> workspace.

:func:`plan` runs the pipeline of Nyga et al. (CoRL 2018) on mlnplan's engine. Each decision is
an inference on the ground plan model (``kb/household.mln``, :mod:`.model`); this module only
prepares evidence (:mod:`.evidence`) and reads the marginals back:

1. the instruction is parsed (:func:`mlnplan.language.parse_instruction`);
2. for each of its actions the verb's and objects' senses and the action core are inferred
   jointly (part A);
3. the sheets of that core compete, with "no known procedure" among them (part B), ranked by
   how well the title covers the instruction and how well the workspace can provide what the
   steps need; steps whose core has sheets of its own are refined the same way;
4. every object the steps need is bound to a workspace object — its own type, a kind of it, or
   a close substitute — or to "not in view" (part C);
5. for what is not in view, the storage knowledge gives where to look (part D, :func:`locate`).

Example
-------
>>> p = plan("Boil water.", kitchen_world())            # doctest: +SKIP
>>> p.status, p.procedures[0].title                     # doctest: +SKIP
('planned', 'Boil water.')
"""

from __future__ import annotations

import time

from mlnplan.plans import evidence as ev
from mlnplan.plans.model import plan_model, run
from mlnplan.plans.plan_types import (NOT_UNDERSTOOD, PLANNED, UNKNOWN_TASK, Binding, Context,
                                      Location, LocationDistribution, Plan, PlanStep, Procedure,
                                      TaskFrame)
from mlnplan.plans.world import DEFAULT_ABSTRACTIONS, World, check_types, kitchen_world

MAX_DEPTH = 2


_LOCATED: list = []   # [(kb, world, sim, mln, {concept: LocationDistribution})], newest last


def _located_memo(kb, world, sim, mln) -> dict:
    """Part D's answers (``locate`` without ``not_in``) for one knowledge base, world, taxonomy
    and model, shared by the plans made with them (a dialogue turn plans several times in the
    same workspace). Keyed by identity, the objects kept alive in the entry; the last 8
    combinations are kept."""
    for entry in _LOCATED:
        if entry[0] is kb and entry[1] is world and entry[2] is sim and entry[3] is mln:
            return entry[4]
    memo: dict = {}
    _LOCATED.append((kb, world, sim, mln, memo))
    del _LOCATED[:-8]
    return memo


class _Session:
    """What one call shares: model, knowledge, taxonomy degrees, sizes for the context report."""

    def __init__(self, kb, world, sim, mln):
        self.kb, self.world, self.sim, self.mln = kb, world, sim, mln
        self.atoms = 0
        self.factors = 0
        self.sheets_grounded: set[int] = set()
        self.located = _located_memo(kb, world, sim, mln)
        self.abstract = tuple(dict.fromkeys(DEFAULT_ABSTRACTIONS + (world.abstractions if world else ())))

    def infer(self, evidence):
        r = run(self.mln, evidence)
        self.atoms += r.n_ground_atoms
        self.factors += r.n_ground_factors
        return r


def _defaults(world, kb, sim, mln):
    if kb is None:
        from mlnplan.plans.knowledge import default_kb

        kb = default_kb()
    if world is None:
        world = kitchen_world()
    if not isinstance(world, World):
        raise TypeError(f"world must be a mlnplan.plans.World, not {type(world).__name__}")
    if sim is None:
        from mlnplan.plans.similarity import default_similarity

        sim = default_similarity()
    check_types(world, sim.tx)
    return world, kb, sim, (mln if mln is not None else plan_model())


# -- A: the task frame -----------------------------------------------------------------------
def _noun_tokens(parsed, action):
    """(constant, lemma) of the action's object heads and the modifier nouns ("strawberry")."""
    heads, mods = [], []

    def visit(np):
        t = parsed.token(np.referent)
        if t.category in ("NOUN", "UNK", None) or t.pos.startswith("NN"):
            heads.append((t.constant, t.lemma))
        for i in np.compounds + np.modifiers:
            m = parsed.token(i)
            mods.append(m.lemma)
        if np.partitive is not None and np.partitive.referent != np.referent:
            visit(np.partitive)

    for np in action.objects:
        visit(np)
    for r in action.roles:
        for np in r.objects:
            visit(np)
    return list(dict.fromkeys(heads)), mods


def infer_frame(session, parsed, action) -> TaskFrame:
    """The action core and senses of one parsed action (part A)."""
    verb = parsed.token(action.verb)
    args, mods = _noun_tokens(parsed, action)
    vlemma = action.lemma if session.sim.tx.senses(action.lemma, pos="v") else verb.lemma
    evidence, candidates = ev.frame_evidence((verb.constant, vlemma), args, session.kb,
                                             session.sim)
    r = session.infer(evidence)
    cores = r.block("action_core", verb.constant)
    core = max(sorted(cores), key=cores.get) if cores else ev.UNKNOWN_CORE
    objects = []
    for const, _ in args:
        if const not in candidates:
            continue
        senses = r.block("has_sense", const)
        s = max(sorted(senses), key=senses.get)
        objects.append((const, s, senses[s]))
    vs = r.block("verb_sense", verb.constant)
    vsense = max(sorted(vs), key=vs.get) if vs else None
    mentioned = []
    for m in mods:
        found = session.sim.tx.senses(m, pos="n")
        if found:
            mentioned.append(found[0].name)
    return TaskFrame(core, cores.get(core, 0.0), verb.constant, vsense, tuple(objects),
                     tuple(mentioned))


# -- B: the procedure --------------------------------------------------------------------------
def rank_sheets(session, core, senses, lead=None) -> tuple[tuple[Procedure, ...], float]:
    """Candidate sheets of ``core`` ranked by the engine; returns them and P(no sheet).
    ``lead``: the sense of what the task acts on (:func:`~mlnplan.plans.evidence.sheet_evidence`)."""
    kb = session.kb
    cands = [(i, s) for i, s in enumerate(kb.sheets) if s.steps and s.frame.core == core]
    if not cands:
        return (), 1.0
    session.sheets_grounded.update(i for i, _ in cands)
    needs = [c for _, s in cands for c, _ in ev.needed_concepts(s)
             if not _is_abstract(session, c)]
    findable = kept_in_view(needs, session.world, kb=kb, sim=session.sim, mln=session.mln,
                            memo=session.located)
    evidence = ev.sheet_evidence(tuple(senses), cands, session.world, session.sim,
                                 abstract=session.abstract, findable=findable, lead=lead)
    r = session.infer(evidence)
    probs = r.block("achieved_by", ev.TASK)
    procs = []
    for i, s in cands:
        procs.append(Procedure(s.title, i, probs.get(f"h{i}", 0.0), source=s.source))
    procs.sort(key=lambda p: (-p.probability, p.index))
    return tuple(procs), probs.get(ev.NO_SHEET, 0.0)


# -- C and D: bindings -------------------------------------------------------------------------
def _is_abstract(session, concept) -> bool:
    return any(session.sim.is_a(concept, a) for a in session.abstract)


def _bind(session, symbols, mentioned, products=frozenset()) -> dict:
    """``{(concept, props): Binding-fields}`` for every needed (concept, properties).

    A product of the procedure (the milkshake of "Make a milkshake.") that is not in view is
    what the steps make, so nobody looks for it.
    """
    out = {}
    concrete = [(f"x{k}", c, p) for k, (c, p) in enumerate(symbols)]
    if not concrete:
        return out
    evidence = ev.grounding_evidence(concrete, session.world, session.sim, mentioned=mentioned)
    r = session.infer(evidence)
    for name, concept, props in concrete:
        block = r.block("grounds", name)
        ranked = sorted(block.items(), key=lambda kv: (-kv[1], kv[0]))
        best, p = ranked[0] if ranked else (ev.UNSEEN, 0.0)
        alts = tuple((o, v) for o, v in ranked[:4])
        if (best == ev.UNSEEN or not ranked) and concept in products:
            out[(concept, props)] = dict(object=None, object_type=None, probability=p,
                                         product=True, alternatives=alts)
        elif best == ev.UNSEEN or not ranked:
            dist = session.located.get(concept)
            if dist is None:
                dist = session.located[concept] = locate(concept, session.world, kb=session.kb,
                                                         sim=session.sim, mln=session.mln)
            out[(concept, props)] = dict(object=None, object_type=None, probability=p,
                                         locations=dist.locations, alternatives=alts)
        else:
            t = session.world.object(best).type
            out[(concept, props)] = dict(object=best, object_type=t, probability=p,
                                         substituted=not session.sim.is_a(t, concept),
                                         alternatives=alts)
    return out


def _specialise(sheet, senses, sim):
    """Title fillers the instruction names more specifically ("Serve a beverage." asked as
    "Serve the milkshake."): map each to the instruction's sense."""
    out = {}
    for _, f in sheet.frame.objects:
        for s in senses:
            if s != f.sense and sim.is_a(s, f.sense):
                out[f.sense] = s
    return out


def _expand(session, sheet, senses, depth, steps_out, mentioned):
    """Append the (refined) step frames of ``sheet`` to ``steps_out`` as (sentence, frame, depth)."""
    subst = _specialise(sheet, senses, session.sim)
    for step in sheet.steps:
        for frame in step.frames:
            roles = tuple((r, f.__class__(subst.get(f.sense, f.sense), f.properties))
                          for r, f in frame.roles)
            frame = frame.__class__(frame.core, roles)
            core = session.kb.cores.get(frame.core)
            fsenses = [f.sense for r, f in frame.objects if r not in ev.ABSTRACT_ROLES]
            if depth < MAX_DEPTH and core is not None and not core.executable and fsenses:
                procs, p_none = rank_sheets(session, frame.core, fsenses, frame_lead(frame, session.kb))
                if procs and procs[0].probability > p_none and procs[0].index != sheet_index(session, sheet):
                    sub = session.kb.sheets[procs[0].index]
                    steps_out.append((step.sentence, frame, depth, True))
                    _expand(session, sub, fsenses, depth + 1, steps_out, mentioned)
                    continue
            steps_out.append((step.sentence, frame, depth, False))


def task_lead(parsed, action, task) -> str | None:
    """The sense of what an instruction acts on: its first direct object's (part A's sense)."""
    rels = ev.argument_relations(parsed, action)
    return next((s for c, s, _ in task.objects if rels.get(c) == "dobj"), None)


def frame_lead(frame, kb) -> str | None:
    """The sense of what a frame acts on: the filler of its core's lead role
    (:func:`~mlnplan.plans.evidence.lead_role`), as a sheet's title or step states it."""
    lead = ev.lead_role(kb.cores.get(frame.core))
    filler = frame.role(lead) if lead is not None else None
    return filler.sense if filler is not None else None


def sheet_index(session, sheet) -> int:
    for i, s in enumerate(session.kb.sheets):
        if s is sheet:
            return i
    return -1


#: Roles whose filler a procedure makes rather than uses ("Make a milkshake.": the milkshake),
#: unless it is fetched (:func:`_products`).
PRODUCT_ROLES = frozenset({"obj_to_be_cooked"})


def _products(sheet, kb, sim) -> set[str]:
    """The things ``sheet`` makes: its title's fillers of a product role, except those that
    exist before it starts — a storage fact keeps them somewhere, or its first step already
    acts on them or on a kind of them ("Prepare a fruit.": "Place the fruit on the table.";
    "Make toast." makes the toast: its first step puts the bread in)."""
    first = ([f.sense for fr in sheet.steps[0].frames for _, f in fr.objects]
             if sheet.steps else [])
    return {f.sense for r, f in sheet.frame.objects if r in PRODUCT_ROLES
            and not any(sim.is_a(f.sense, t) for t, _ in kb.storage)
            and not any(sim.is_a(x, f.sense) for x in first)}


def _steps(session, raw, mentioned, products=frozenset()) -> tuple[PlanStep, ...]:
    symbols = []
    for _, frame, _, refined in raw:
        if refined:
            continue
        for role, f in frame.objects:
            if role in ev.ABSTRACT_ROLES or _is_abstract(session, f.sense):
                continue
            symbols.append((f.sense, f.properties))
    symbols = list(dict.fromkeys(symbols))
    bound = _bind(session, symbols, mentioned, products)
    out = []
    for sentence, frame, depth, refined in raw:
        bindings = []
        for role, f in frame.roles:
            if role == "action_verb":
                continue
            if role in ev.ABSTRACT_ROLES or _is_abstract(session, f.sense) or refined:
                bindings.append(Binding(role, f.sense, f.properties, abstract=True,
                                        probability=1.0))
                continue
            bindings.append(Binding(role, f.sense, f.properties, **bound[(f.sense, f.properties)]))
        core = session.kb.cores.get(frame.core)
        out.append(PlanStep(sentence, frame.core, tuple(bindings),
                            executable=bool(core and core.executable) and not refined,
                            depth=depth))
    return tuple(out)


# -- the entry points --------------------------------------------------------------------------
def question_for(text: str) -> str:
    """The question that asks for a missing procedure: "How do I prepare breakfast?"."""
    from mlnplan.language.phrasing import as_heard

    return f"How do I {as_heard(text)}?"


def plan(text: str, world: World | None = None, *, kb=None, sim=None, mln=None) -> Plan:
    """Infer a plan for the instruction ``text`` in ``world`` (default: the built-in kitchen).

    Parameters
    ----------
    text : str
        An imperative instruction ("Make a strawberry milkshake.").
    world : World, optional
        The workspace (:func:`mlnplan.plans.load_world`); default :func:`kitchen_world`.
    kb : KnowledgeBase, optional
        Default: the bundled sheets (:func:`mlnplan.plans.default_kb`).

    Returns
    -------
    Plan
        ``status`` ``"planned"`` with bound steps, ``"unknown_task"`` with the question to ask,
        or ``"not_understood"``.
    """
    from mlnplan.errors import MLNSyntaxError
    from mlnplan.language.instructions import parse_instruction

    t0 = time.perf_counter()
    world, kb, sim, mln = _defaults(world, kb, sim, mln)
    session = _Session(kb, world, sim, mln)
    touched0 = set(sim.touched)
    sim.touched = set()
    try:
        try:
            parsed = parse_instruction(text)
        except MLNSyntaxError as exc:
            return Plan(text, NOT_UNDERSTOOD, notes=(str(exc).splitlines()[0],))
        if not parsed.actions:
            return Plan(text, NOT_UNDERSTOOD, notes=("no action verb found",))
        raw: list = []
        products: set[str] = set()
        procedures: tuple[Procedure, ...] = ()
        probability = 1.0
        first_task = None
        mentioned: list[str] = []
        for action in parsed.actions:
            task = infer_frame(session, parsed, action)
            first_task = first_task or task
            mentioned.extend(task.mentioned)
            senses = [s for _, s, _ in task.objects]
            if task.core == ev.UNKNOWN_CORE:
                return _finish(session, Plan(text, UNKNOWN_TASK, task=task,
                                             question=question_for(text)), t0)
            procs, p_none = rank_sheets(session, task.core, senses, task_lead(parsed, action, task))
            core = kb.cores.get(task.core)
            if procs and procs[0].probability >= p_none:
                if not procedures:
                    procedures = procs
                probability *= procs[0].probability
                chosen = kb.sheets[procs[0].index]
                products |= _products(chosen, kb, sim)
                products |= {s for s in senses if any(sim.is_a(s, p) for p in products)}
                _expand(session, chosen, senses, 0, raw, mentioned)
            elif core is not None and core.executable and (
                    frame := _direct_frame(session, task, parsed, action)) is not None:
                probability *= p_none
                raw.append((parsed.text, frame, 0, False))
            else:
                return _finish(session, Plan(text, UNKNOWN_TASK, task=task, procedures=procs,
                                             question=question_for(text)), t0)
        steps = _steps(session, raw, tuple(mentioned), frozenset(products))
        return _finish(session, Plan(text, PLANNED, task=first_task, steps=steps,
                                     probability=probability, procedures=procedures), t0)
    finally:
        sim.touched |= touched0


def _direct_frame(session, task, parsed, action):
    """An executable instruction as its own one-step frame, roles labelled by part E as for a
    taught step (:func:`~mlnplan.plans.annotate.frame_of`); ``None`` when it leaves the core's
    lead role unfilled (a Putting without ``obj_to_be_put``: put what?) — then the task
    needs a procedure, and the planner asks for one."""
    from mlnplan.plans.annotate import frame_of
    from mlnplan.plans.roles import infer_roles

    senses = {c: s for c, s, _ in task.objects}
    frame = frame_of(task, infer_roles(session, task.core, parsed, action, senses), session.kb)
    lead = ev.lead_role(session.kb.cores.get(task.core))
    if lead is not None and frame.role(lead) is None:
        return None
    return frame


def _finish(session, p: Plan, t0) -> Plan:
    from dataclasses import replace

    tx = session.sim.tx
    ctx = Context(len(session.sim.touched), tx.synset_count(), len(session.sheets_grounded),
                  len(session.kb.sheets), session.atoms, session.factors,
                  time.perf_counter() - t0)
    return replace(p, context=ctx)


def resolve_thing(thing: str, kb, sim) -> str:
    """A synset name for ``thing``: itself if a synset name, else the word's sense the sheets
    use, else its first noun sense."""
    from mlnplan.errors import UnknownWordError

    tx = sim.tx
    if tx.has_synset(thing):
        return thing
    word = thing.strip().replace(" ", "_")
    senses = [s.name for s in tx.senses(word, pos="n")]
    if not senses:
        raise UnknownWordError(f"WordNet has no noun {thing!r}")
    known = {t for t, _ in kb.storage} | {f.sense for fr in kb.all_frames for _, f in fr.objects}
    for s in senses:
        if s in known:
            return s
    return senses[0]


def locate(thing: str, world: World | None = None, *, kb=None, not_in=(), sim=None,
           mln=None) -> LocationDistribution:
    """Where to look for ``thing`` (a synset name or a plain noun): a distribution over the
    storage places the knowledge base names, from the engine (part D).

    ``not_in`` lists places (synsets or words) known not to hold it; the world's ``not_at``
    facts about the thing count too.
    """
    t0 = time.perf_counter()
    world, kb, sim, mln = _defaults(world, kb, sim, mln)
    synset = resolve_thing(thing, kb, sim)
    excluded = []
    for p in not_in:
        excluded.append(p if sim.tx.has_synset(p) else resolve_place(p, kb, sim))
    excluded += [p for t, p in world.not_at if t == synset]
    evidence, places, relatives = ev.location_evidence(synset, kb, sim, excluded=excluded)
    if not places:
        return LocationDistribution(synset, (), tuple(excluded), relatives, time.perf_counter() - t0)
    r = run(mln, evidence)
    block = r.block("located_in", ev.QUERY)
    locs = []
    for k, p in enumerate(places):
        obj = next((o.id for o in world.objects if sim.is_a(o.type, p)), None)
        locs.append(Location(p, block.get(f"p{k}", 0.0), obj))
    locs.sort(key=lambda l: (-l.probability, l.place))
    return LocationDistribution(synset, tuple(locs), tuple(dict.fromkeys(excluded)), relatives,
                                time.perf_counter() - t0)


def kept_in_view(concepts, world, *, kb, sim, mln, memo: dict | None = None) -> dict[str, float]:
    """``{concept: probability that it is kept in a storage place the workspace shows}`` for
    the ``concepts`` not in view (part D, :func:`locate`; the world's ``not_at`` facts
    count); empty when the workspace shows no storage place. Part B's ``misfit`` reads it.
    ``memo`` (``{concept: LocationDistribution}``) keeps part D's answers across calls with
    the same world, knowledge and model (one plan ranks the sheets of several cores and
    sub-tasks, which share objects, and binds them)."""
    if world is None or not any(sim.is_a(o.type, p) for o in world.objects for p in kb.places):
        return {}
    memo = {} if memo is None else memo
    out = {}
    for c in dict.fromkeys(concepts):
        if c in out or ev.available(c, world, sim):
            continue
        d = memo.get(c)
        if d is None:
            d = memo[c] = locate(c, world, kb=kb, sim=sim, mln=mln)
        out[c] = sum(l.probability for l in d.locations if l.object is not None)
    return out


def resolve_place(word: str, kb, sim) -> str:
    """The storage place a word names ("fridge" -> electric_refrigerator.n.01)."""
    from mlnplan.errors import UnknownWordError

    key = word.strip().replace(" ", "_")
    senses = [s.name for s in sim.tx.senses(key, pos="n")]
    for s in senses:
        for p in kb.places:
            if s == p or sim.is_a(s, p) or sim.is_a(p, s):
                return p
    if senses:
        return senses[0]
    raise UnknownWordError(f"WordNet has no noun {word!r}")
