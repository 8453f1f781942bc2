"""Phrasing typed results as the robot's replies: plans, places to look, the workspace, the
knowledge base, and the engine calls behind an answer (``:why``).

Every function here only formats what it is given: the content (which procedure, which object,
which probability) comes from :mod:`mlnplan.plans` results.
"""

from __future__ import annotations

from mlnplan.dialogue.resolve import spoken


def _p(x: float) -> str:
    return f"{x:.2f}"


def _place(loc, tx) -> str:
    return loc.object if loc.object else spoken(loc.place, tx)


def places(locations, tx, *, limit: int = 3) -> str:
    """``fridge 0.63, cabinet 0.30, cupboard 0.04`` (workspace ids where there are some)."""
    return ", ".join(f"{_place(l, tx)} {_p(l.probability)}" for l in locations[:limit])


def _binding(b, tx) -> str | None:
    if b.abstract:
        return None
    props = f" ({', '.join(b.properties)})" if b.properties else ""
    what = f"{spoken(b.concept, tx)}{props}"
    if b.product:
        return f"{b.role} = {what} (what this makes)"
    if b.object is not None:
        if b.substituted:
            return (f"{b.role} = {b.object} instead of {what} (substitute, "
                    f"p={_p(b.probability)})")
        return f"{b.role} = {b.object}"
    where = places(b.locations, tx)
    return f"{b.role} = {what}: not in view" + (f", look in: {where}" if where else "")


def plan_text(plan, tx) -> str:
    """The steps of a planned :class:`~mlnplan.plans.Plan`, numbered, with their roles."""
    lines = []
    best = plan.sheet
    if best is not None:
        origin = f", {best.source}" if best.source else ""
        lines.append(f"Procedure: {best.title!r} (p={_p(best.probability)}{origin}).")
    k = 0
    previous = None
    for s in plan.steps:
        roles = [t for t in (_binding(b, tx) for b in s.bindings) if t]
        frame = (f"[{s.core}" + (": " + "; ".join(roles) if roles else "") + "]"
                 if s.executable or roles else "")
        # one sentence read as two actions ("Slice some fruits and add them.": Cutting, then
        # Adding) is one step with two frames, not the sentence twice (a step said twice in
        # a row, with the same action, stays two steps)
        if previous is not None and previous[:2] == (s.sentence, s.depth) and previous[2] != s.core:
            if frame:
                lines[-1] += (" " if lines[-1].endswith("]") else "  ") + frame
            continue
        previous = (s.sentence, s.depth, s.core)
        k += 1
        line = f"{'  ' * (s.depth + 1)}{k}. {s.sentence}"
        lines.append(line + (f"  {frame}" if frame else ""))
    missing = {b.concept: b for b in plan.missing() if not b.product}
    if missing:
        lines.append("Not in view: " + "; ".join(
            f"{spoken(c, tx)} (look in: {places(b.locations, tx)})" for c, b in missing.items()))
    return "\n".join(lines)


def location_text(thing_words: str, dist, tx) -> str:
    """Where to look for something not in view."""
    if not dist.locations:
        return f"I don't see any {thing_words}, and I know of no place where it is kept."
    return (f"I don't see any {thing_words}. I would look in: {places(dist.locations, tx)}.")


def world_text(world, tx) -> str:
    """The workspace, one object a line."""
    lines = [f"Workspace{' ' + world.source if world.source else ''}: "
             f"{len(world.objects)} objects"]
    for o in world.objects:
        extra = []
        if o.properties:
            extra.append(", ".join(o.properties))
        if o.on:
            extra.append(f"on {o.on}")
        if o.inside:
            extra.append(f"in {o.inside}")
        tail = f" ({'; '.join(extra)})" if extra else ""
        lines.append(f"  {o.id}: {_called(o, tx)} [{o.type}]{tail}")
    if world.absent:
        lines.append("  known to be absent: " + ", ".join(world.absent))
    for t, p in world.not_at:
        lines.append(f"  {t} is not at {p}")
    return "\n".join(lines)


def _called(o, tx) -> str:
    """What to call a workspace object: its id when that is one of its type's words (the
    cereal of type grain.n.02 is "cereal", not "grain"), else the type's first word."""
    try:
        if o.id.lower() in tx.sense(o.type).lemmas:
            return o.id.replace("_", " ")
    except Exception:  # noqa: BLE001 - a name to print must never fail a reply
        pass
    return spoken(o.type, tx)


def kb_text(kb, learned, store_path, what: str) -> str:
    """``:kb`` (a summary), ``:kb tasks``, ``:kb sheets`` (what was learned), ``:kb facts``."""
    from mlnplan.plans.sheets import format_sheets

    if what == "tasks":
        tasks = kb.tasks()
        taught = {s.title for s in learned if s.steps}
        return f"I know how to do {len(tasks)} things:\n" + "\n".join(
            f"  {t}" + ("  (learned)" if t in taught else "") for t in tasks)
    if what == "sheets":
        if not learned:
            return f"Nothing learned yet (learned knowledge goes to {store_path})."
        return f"Learned ({store_path}):\n" + format_sheets(learned).rstrip()
    if what == "facts":
        return f"Where things are kept ({len(kb.storage)} facts):\n" + "\n".join(
            f"  {t} -> {p}" for t, p in kb.storage)
    return (f"Knowledge: {len(kb.howtos)} procedures for {len(kb.tasks())} tasks, "
            f"{len(kb.storage)} storage facts, {len(learned)} sheets learned in dialogue "
            f"(kept in {store_path}).\n"
            "  :kb tasks | :kb sheets | :kb facts for more.")


#: What each query predicate of the plan model decides (the parts of kb/household.mln).
PARTS = {"action_core": "A: senses and action core", "achieved_by": "B: the procedure",
         "grounds": "C: grounding in the workspace", "located_in": "D: where to look"}


def why_text(explanation, mln, *, atoms: int = 6, formulas: int = 4) -> str:
    """The engine calls behind the last answer: per call, the part of the plan model, its
    formulas (with weights), the strongest evidence atoms and the query marginals."""
    if explanation is None or not explanation.calls:
        return "Nothing to explain yet: ask me something or give me an instruction first."
    n = len(explanation.calls)
    lines = [f"Behind {explanation.subject!r}: {n} inference call{'s' if n != 1 else ''} on "
             "the plan model (exact inference, mlnplan.infer)."]
    for n, (evidence, run) in enumerate(explanation.calls, start=1):
        queries = set(evidence.queries)
        part = next((v for k, v in PARTS.items() if k in queries), ", ".join(sorted(queries)))
        lines.append(f"{n}. {part}: {len(evidence.atoms)} evidence atoms, "
                     f"{run.n_ground_atoms} ground atoms, {run.n_ground_factors} factors, "
                     f"{run.seconds:.3f} s")
        used = [wf for wf in mln.formulas
                if queries & {a.predicate for a in wf.formula.atoms()}]
        for wf in used[:formulas]:
            w = "hard" if wf.hard else f"{wf.weight:+.3f}"
            lines.append(f"   formula {w}  {wf.formula}")
        if len(used) > formulas:
            lines.append(f"   ... and {len(used) - formulas} more formulas")
        strongest = sorted(evidence.atoms, key=lambda av: (-av[1], str(av[0])))[:atoms]
        if strongest:
            lines.append("   evidence: " + ", ".join(f"{a} = {v:.2f}" if v < 1 else str(a)
                                                    for a, v in strongest)
                         + (" ..." if len(evidence.atoms) > atoms else ""))
        marg = sorted(((a, v) for a, v in run.marginals.items() if a.predicate in queries),
                      key=lambda av: (-av[1], str(av[0])))[:atoms]
        if marg:
            lines.append("   probabilities: " + ", ".join(f"P({a}) = {v:.3f}" for a, v in marg))
            legend = _legend(marg, explanation.kb) + _symbols(run, explanation.symbols)
            if legend:
                lines.append("   where " + ", ".join(legend))
    return "\n".join(lines)


def _symbols(run, symbols) -> list[str]:
    """``x0 = grain.n.02, ...`` for a grounding call (part C), when the plan's symbols agree
    with its marginals (each symbol's most probable object is the one the plan bound); else
    nothing rather than a wrong legend."""
    from mlnplan.plans.evidence import UNSEEN

    best: dict[str, tuple[float, str]] = {}
    for atom, v in run.marginals.items():
        if atom.predicate == "grounds":
            x, o = (str(a) for a in atom.args)
            if (-v, o) < (-best.get(x, (-1.0, ""))[0], best.get(x, (-1.0, ""))[1]):
                best[x] = (v, o)   # ties to the smaller id, as the planner breaks them
    if not best or len(best) != len(symbols):
        return []
    for k, (concept, obj) in enumerate(symbols):
        if best.get(f"x{k}", (0.0, None))[1] != (obj if obj is not None else UNSEEN):
            return []
    return [f"x{k} = {concept}" for k, (concept, _) in enumerate(symbols)]


def _legend(marginals, kb) -> list[str]:
    """What the constants of the shown marginals stand for: ``h12`` is sheet 12 of the
    knowledge base (part B, :func:`mlnplan.plans.evidence.sheet_evidence`), ``p3`` storage
    place 3 (part D, ``kb.places``)."""
    import re

    if kb is None:
        return []
    out = []
    for atom, _ in marginals:
        for arg in atom.args:
            m = re.fullmatch(r"([hp])(\d+)", str(arg))
            if m is None:
                continue
            k = int(m.group(2))
            if m.group(1) == "h" and atom.predicate == "achieved_by" and k < len(kb.sheets):
                text = f"{arg} = {kb.sheets[k].title!r}"
            elif m.group(1) == "p" and atom.predicate == "located_in" and k < len(kb.places):
                text = f"{arg} = {kb.places[k]}"
            else:
                continue
            if text not in out:
                out.append(text)
    return out
