"""Role labelling (part E of ``kb/household.mln``): which action role each object fills.

Given an action's core and its objects' senses (part A), the engine labels every object with
one of the core's roles or ``NoRole``, from two kinds of evidence: how close the object's
sense is to the fillers the sheets put in each role (``role_like``), and which roles the
sheets fill with arguments of the object's syntactic relation — a direct object, or the
object of "into", "with", "on" ... (``rel_seen``, ``rel_first``); a role is filled at most
once (a soft formula). The weights are learned from the sheets (:mod:`.training`, part E),
each sentence's statistics computed without its own sheet.

Example
-------
>>> s = annotate_sheet("Make tea.", ["Put the tea bag into the cup."])   # doctest: +SKIP
>>> s.steps[0].frames[0].roles                                          # doctest: +SKIP
(('action_verb', RoleFiller('put.v.01')), ('obj_to_be_put', RoleFiller('tea_bag.n.01')),
 ('location', RoleFiller('cup.n.01')))
"""

from __future__ import annotations

from mlnplan.plans import evidence as ev

_SHEET_RELATIONS: dict = {}    # (id(sim), sheet) -> ((core, role, relation), ...)


def parse(sentence):
    """The instruction parse of ``sentence`` (memoised), ``None`` when it does not parse."""
    from mlnplan.plans.training import _parse

    return _parse(sentence)


def token_senses(tx, lemma, extra=()) -> list[str]:
    return [s.name for s in tx.senses(lemma, pos="n")] + sorted(extra)


def align(parsed, action, frame, sim, extra) -> dict[str, str]:
    """``{noun constant: role}`` for the action's nouns that name one of ``frame``'s fillers
    (one of the noun's WordNet senses, or of the senses the sheets give its lemma)."""
    tx = sim.tx
    out: dict[str, str] = {}
    rels = ev.argument_relations(parsed, action)
    for const in rels:
        t = next(t for t in parsed.tokens if t.constant == const)
        cands = token_senses(tx, t.lemma, extra.get(t.lemma, ()))
        for role, filler in frame.objects:
            if filler.sense in cands and role not in out.values():
                out[const] = role
                break
    return out


def _sheet_relations(sheet, sim) -> tuple:
    key = (id(sim), sheet)
    got = _SHEET_RELATIONS.get(key)
    if got is not None:
        return got
    from mlnplan.plans.knowledge import _sheet_word_senses

    extra = _sheet_word_senses(sheet, sim)
    out = []
    pairs = [(sheet.title, sheet.frame)] + [(st.sentence, f) for st in sheet.steps
                                           for f in st.frames]
    for sentence, frame in pairs:
        parsed = parse(sentence)
        if parsed is None or not frame.objects:
            continue
        for action in parsed.actions:
            roles = align(parsed, action, frame, sim, extra)
            if roles:
                rels = ev.argument_relations(parsed, action)
                out.extend((frame.core, r, rels[c]) for c, r in roles.items())
                break
    got = _SHEET_RELATIONS[key] = tuple(out)
    return got


def role_relations(kb, sim, core: str | None = None) -> dict:
    """``{(core, role): {relation: count}}`` over the sheets of ``kb``: how the sheets'
    sentences express each role (cached per sheet). With ``core``, only that core's entries,
    from the sheets that have a frame of it (the others' sentences are not parsed)."""
    out: dict = {}
    for sheet in kb.sheets:
        if core is not None and sheet.frame.core != core and not any(
                f.core == core for st in sheet.steps for f in st.frames):
            continue
        for c, role, rel in _sheet_relations(sheet, sim):
            if core is not None and c != core:
                continue
            d = out.setdefault((c, role), {})
            d[rel] = d.get(rel, 0) + 1
    return out


def infer_roles(session, core, parsed, action, senses) -> dict[str, tuple[str, float]]:
    """``{noun constant: (role, probability)}`` from the engine (part E); ``senses`` maps the
    constants to their (part A) senses. Nouns labelled ``NoRole`` are left out."""
    rels = ev.argument_relations(parsed, action)
    words = [(c, senses[c], rels.get(c, "dobj")) for c in senses]
    if not words or core not in session.kb.cores:
        return {}
    e = ev.role_evidence(core, words, session.kb, session.sim,
                         role_relations(session.kb, session.sim, core))
    r = session.infer(e)
    out = {}
    for c, _, _ in words:
        block = r.block("action_role", c)
        if not block:
            continue
        role = max(sorted(block), key=block.get)
        if role != ev.NO_ROLE:
            out[c] = (role, block[role])
    return out
