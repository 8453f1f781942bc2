"""Facts a person states, applied to the workspace or the knowledge base.

* ``property``: "the box on the left is empty" -> ``World.with_properties`` (the opposite
  state the plan model knows, ``full``, is dropped: :data:`mlnplan.plans.evidence.OPPOSITES`);
* ``location``: "the milk is not in the fridge" -> ``World.with_not_at`` and the new places
  to look (:func:`mlnplan.plans.locate`, the paper's Figure 4); "the milk is in the fridge"
  puts (or moves) the object there;
* ``absent``: "there is no glass" -> ``World.with_absent`` (objects of that type leave the
  workspace); ``present``: "there is an apple on the table" -> ``World.with_object``;
* ``storage``: "the jam is kept in the fridge" -> a Storing sheet in the knowledge base.
"""

from __future__ import annotations

from dataclasses import replace

from mlnplan.dialogue import render
from mlnplan.dialogue.resolve import place_sense, resolve, spoken

_INSIDE = frozenset({"in", "into", "inside", "within"})


def new_id(lemma: str, world) -> str:
    """A fresh object id for a thing called ``lemma`` (``apple``, ``apple_2``, ...)."""
    base = lemma.lower().replace(" ", "_")
    oid, k = base, 1
    while world.has(oid):
        k += 1
        oid = f"{base}_{k}"
    return oid


def _which(ref, name: str):
    return (f"I see {len(ref.objects)} of those ({', '.join(ref.objects)}); which one do you "
            f"mean? Say e.g. 'the {name} on the left' or use its name.")


def apply_fact(dialogue, state, f):
    """The new state and the reply for the :class:`~mlnplan.dialogue.utterance_types.Fact` ``f``."""
    from mlnplan.dialogue.manager import Explanation, Reply, _unknown

    w, kb, sim, tx = state.world, state.kb, dialogue.sim, dialogue.tx
    ref = resolve(f.subject, w, kb, sim)
    if ref.unknown:
        return state, Reply(_unknown(ref.unknown), "not_understood")
    name = f.subject.text
    if f.kind == "property":
        if not ref.objects:
            return state, Reply(f"I don't see {name} here (:world shows what I see).",
                                "not_understood")
        if len(ref.objects) > 1 and not f.subject.descriptors:
            return state, Reply(_which(ref, f.subject.head), "question")
        from mlnplan.plans.evidence import OPPOSITES

        oid = ref.objects[0]
        props = f.properties
        if f.negated:
            new = w.with_properties(oid, remove=props)
        else:
            new = w.with_properties(oid, add=props,
                                    remove=[OPPOSITES[p] for p in props if p in OPPOSITES])
        state = replace(state, world=new)
        now = ", ".join(new.object(oid).properties) or "no particular state"
        return state, Reply(f"OK: {oid} is {'not ' if f.negated else ''}"
                            f"{' and '.join(props)} (now: {now}).", "fact")
    if f.kind in ("absent", "present") or f.place is None:
        return _presence(dialogue, state, f, ref)
    pid, place = place_sense(f.place.phrase, w, kb, sim)
    if place is None:
        return state, Reply(f"I don't know the place {f.place.phrase.text!r}.", "not_understood")
    thing = w.object(ref.objects[0]).type if ref.objects else ref.sense
    if f.kind == "storage":
        return dialogue._remember_storage(state, f"Keep {name} in {f.place.phrase.text}",
                                          thing, place)
    if f.negated:
        new = w.with_not_at(thing, place)
        for oid in ref.objects:
            o = new.object(oid)
            if pid is not None and pid in (o.on, o.inside):
                new = new.with_object(replace(o, on=None if o.on == pid else o.on,
                                              inside=None if o.inside == pid else o.inside))
        state = replace(state, world=new)
        if ref.objects:
            return state, Reply(f"OK: {', '.join(ref.objects)} not {f.place.preposition} "
                                f"{f.place.phrase.text}.", "fact")
        from mlnplan.plans.model import recording
        from mlnplan.plans.planner import locate

        with recording() as calls:
            dist = locate(thing, new, kb=kb, sim=sim)
        dialogue.last = Explanation(f"{name} is not in {f.place.phrase.text}", tuple(calls),
                                    kb)
        return state, Reply(f"OK, {name} is not {f.place.preposition} {f.place.phrase.text}. "
                            + render.location_text(ref.lemma.replace("_", " "), dist, tx),
                            "fact")
    if pid is None:
        return state, Reply(f"I don't see {f.place.phrase.text} here; add it first "
                            f"(:world add {f.place.phrase.head}).", "not_understood")
    where = {"inside": pid, "on": None} if f.place.preposition in _INSIDE else \
        {"on": pid, "inside": None}
    if ref.objects:
        if len(ref.objects) > 1 and not f.subject.descriptors:
            return state, Reply(_which(ref, f.subject.head), "question")
        o = w.object(ref.objects[0])
        new = w.with_object(replace(o, **where))
        oid = o.id
    else:
        from mlnplan.plans.world import WorldObject

        oid = new_id(ref.lemma, w)
        new = w.with_object(WorldObject(oid, thing, on=where["on"], inside=where["inside"]))
    new = replace(new, not_at=tuple(p for p in new.not_at if p != (thing, place)))
    return replace(state, world=new), Reply(
        f"OK: {oid} [{thing}] is {f.place.preposition} {pid}.", "fact")


def _presence(dialogue, state, f, ref):
    from mlnplan.dialogue.manager import Reply
    from mlnplan.plans.world import WorldObject

    w, tx = state.world, dialogue.tx
    absent = f.kind == "absent" or (f.kind == "location" and f.negated)
    if absent:
        new = w.with_absent(ref.sense)
        for oid in ref.objects:
            new = new.without_object(oid)
        gone = f" ({', '.join(ref.objects)} removed from the workspace)" if ref.objects else ""
        return replace(state, world=new), Reply(
            f"OK: there is no {spoken(ref.sense, tx)} [{ref.sense}] here{gone}.", "fact")
    on = inside = None
    if f.place is not None:
        pid, _ = place_sense(f.place.phrase, w, state.kb, dialogue.sim)
        if pid is None:
            return state, Reply(f"I don't see {f.place.phrase.text} here; add it first "
                                f"(:world add {f.place.phrase.head}).", "not_understood")
        if f.place.preposition in _INSIDE:
            inside = pid
        else:
            on = pid
    oid = new_id(ref.lemma, w)
    new = w.with_object(WorldObject(oid, ref.sense, on=on, inside=inside))
    where = f" on {on}" if on else f" in {inside}" if inside else ""
    return replace(state, world=new), Reply(
        f"OK: I see {oid} [{ref.sense}]{where} now.", "fact")
