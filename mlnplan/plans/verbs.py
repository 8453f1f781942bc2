"""The action verb of frames the sheets leave without one, derived from the sentence's parse.

PRAC's annotations give most frames an ``action_verb`` (``Filling action_verb=fill.v.01 ...``),
but none of its 21 ``Adding`` frames ("Add salami.") and none of its ``Storing`` facts ("Keep
cheese in the fridge."): part A of the plan model learns which verb senses evoke a core from
these verbs, so without them "Add the tea bags." evokes nothing. The sheets' files are left
as they are; when the knowledge base is read (:func:`mlnplan.plans.knowledge.load_kb`) each
frame without a verb gets one from the parse of its sentence
(:func:`mlnplan.language.parse_instruction`):

1. the parse's actions, in order, minus those whose verb can mean the ``action_verb`` of
   another frame of the same step ("Slice some fruits and add them.": ``slice`` is the
   Cutting frame's);
2. of the rest, the first whose verb can mean a sense the frame's core has elsewhere in the
   sheets (an annotated ``Pouring`` frame says ``pour.v.01``), with that sense;
3. otherwise (the core has no verb anywhere, or none of these verbs can mean one), the first
   remaining action, with its verb's first WordNet sense (so the verb-less frames of a step
   take the remaining verbs in order).

A frame whose sentence does not parse, or has no verb left, stays as it is. The parses are
kept in the process (:data:`_VERBS`), and on disk in ``<cache>/plans/`` keyed by the sentence
and the code of :mod:`mlnplan.language`, so a fresh process reads them back without parsing.
"""

from __future__ import annotations

from dataclasses import replace

from mlnplan.plans.sheets import Frame, RoleFiller, Sheet

VERB_ROLE = "action_verb"
_VERBS: dict[str, tuple[str, ...] | None] = {}   # sentence -> verb lemmas of its actions


def _fingerprint() -> str:
    from mlnplan.resources import source_fingerprint

    return source_fingerprint(b"plan-verbs-cache-v1\0", ("language",))[:24]


def _parse_verbs(sentence: str, tx) -> tuple[str, ...] | None:
    from mlnplan.errors import MLNSyntaxError
    from mlnplan.language.instructions import parse_instruction

    try:
        parsed = parse_instruction(sentence)
    except MLNSyntaxError:
        return None
    out = []
    for action in parsed.actions:
        token = parsed.token(action.verb)
        out.append(action.lemma if tx.senses(action.lemma, pos="v") else token.lemma)
    return tuple(out)


def sentence_verbs(sentences, tx) -> dict[str, tuple[str, ...] | None]:
    """``{sentence: verb lemmas of its parsed actions, in order}`` (``None``: no parse)."""
    import json

    from mlnplan.fileio import write_text_atomically
    from mlnplan.taxonomy.wordnet import cache_root

    todo = [s for s in dict.fromkeys(sentences) if s not in _VERBS]
    if todo:
        path = cache_root() / "plans" / f"verbs-{_fingerprint()}.json"
        try:
            stored = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            stored = {}
        fresh = False
        for s in todo:
            if s in stored:
                v = stored[s]
                _VERBS[s] = None if v is None else tuple(v)
            else:
                _VERBS[s] = _parse_verbs(s, tx)
                stored[s] = None if _VERBS[s] is None else list(_VERBS[s])
                fresh = True
        if fresh:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                write_text_atomically(path, json.dumps(stored, sort_keys=True))
            except OSError:
                pass
    return {s: _VERBS[s] for s in sentences}


def _complete(sentence, frames, lemmas, known, tx) -> tuple[Frame, ...]:
    def senses(lemma):
        return [s.name for s in tx.senses(lemma, pos="v")]

    free = list(lemmas)
    for f in frames:
        v = f.role(VERB_ROLE)
        if v is not None:
            hit = next((k for k, lem in enumerate(free) if v.sense in senses(lem)), None)
            if hit is not None:
                free.pop(hit)
    out = []
    for f in frames:
        if f.role(VERB_ROLE) is not None or not free:
            out.append(f)
            continue
        pick = None
        for k, lem in enumerate(free):
            common = [s for s in senses(lem) if s in known.get(f.core, ())]
            if common:
                pick = (k, common[0])
                break
        if pick is None:
            first = senses(free[0])
            pick = (0, first[0]) if first else None
        if pick is None:
            out.append(f)
            continue
        free.pop(pick[0])
        out.append(Frame(f.core, ((VERB_ROLE, RoleFiller(pick[1])),) + f.roles))
    return tuple(out)


def derive_verbs(sheets, tx) -> tuple[Sheet, ...]:
    """``sheets`` with an ``action_verb`` derived for every frame that lacks one (see the
    module notes); sheets that need none are returned as they are."""
    sheets = tuple(sheets)
    pairs = [(sh.title, (sh.frame,)) for sh in sheets] + [
        (st.sentence, st.frames) for sh in sheets for st in sh.steps]
    need = [s for s, frames in pairs if any(f.role(VERB_ROLE) is None for f in frames)]
    if not need:
        return sheets
    known: dict[str, list[str]] = {}
    for _, frames in pairs:
        for f in frames:
            v = f.role(VERB_ROLE)
            if v is not None and v.sense not in known.setdefault(f.core, []):
                known[f.core].append(v.sense)
    verbs = sentence_verbs(need, tx)
    out = []
    for sh in sheets:
        title = sh.frame
        if title.role(VERB_ROLE) is None and verbs.get(sh.title):
            title = _complete(sh.title, (title,), verbs[sh.title], known, tx)[0]
        steps = []
        for st in sh.steps:
            if any(f.role(VERB_ROLE) is None for f in st.frames) and verbs.get(st.sentence):
                st = replace(st, frames=_complete(st.sentence, st.frames, verbs[st.sentence],
                                                  known, tx))
            steps.append(st)
        new = replace(sh, frame=title, steps=tuple(steps))
        out.append(sh if new == sh else new)
    return tuple(out)
