"""What a noun phrase refers to: objects of the workspace, or a WordNet sense.

"the box on the left" is the workspace object whose type is a kind of one of the noun's senses
and whose name, properties or support match the other words ("box_left"); "the milk", when no
object of the workspace is milk, is the sense the knowledge base uses for the word
(:func:`mlnplan.plans.planner.resolve_thing`). Multi-word nouns are WordNet's collocations
("orange juice" -> ``orange_juice``).

Example
-------
>>> from mlnplan.dialogue.utterance_types import Phrase
>>> words_of_id("box_left")
('box', 'left')
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from mlnplan.dialogue.utterance_types import Phrase


def words_of_id(oid: str) -> tuple[str, ...]:
    """The words of an object id (``fruit_basket`` -> fruit, basket)."""
    return tuple(w for w in re.split(r"[_.:'\-\d]+", oid.lower()) if w)


@dataclass(frozen=True, slots=True)
class Reference:
    """What a phrase names: workspace objects (best first) and/or a synset.

    ``objects`` empty and ``sense`` set: a thing not in view. ``unknown``: the words WordNet
    does not know (then ``sense`` is ``None``).
    """

    phrase: Phrase
    lemma: str
    objects: tuple[str, ...] = ()
    sense: str | None = None
    unknown: tuple[str, ...] = ()


def noun_lemma(phrase: Phrase, tx) -> str:
    """The phrase's noun as WordNet spells it: the longest collocation of its last words
    ("orange juice" -> ``orange_juice``), else the head."""
    words = list(phrase.modifiers) + [phrase.head]
    for size in range(min(3, len(words)), 1, -1):
        found = tx.is_collocation(words[-size:], pos="n")
        if found:
            return found
    return phrase.head


def _matches(obj, word: str, world) -> bool:
    if word in words_of_id(obj.id) or word in obj.properties:
        return True
    for ref in (obj.on, obj.inside):
        if ref is not None and word in words_of_id(ref):
            return True
    return False


def resolve(phrase: Phrase, world, kb, sim) -> Reference:
    """The workspace objects and the sense ``phrase`` names (see the module docstring)."""
    from mlnplan.errors import MLNError
    from mlnplan.plans.planner import resolve_thing

    tx = sim.tx
    lemma = noun_lemma(phrase, tx)
    senses = [s.name for s in tx.senses(lemma, pos="n")]
    cands = []
    for o in world.objects:
        named = lemma in (o.id.lower(), "_".join(words_of_id(o.id))) or phrase.head in words_of_id(o.id)
        if named or any(sim.is_a(o.type, s) for s in senses):
            cands.append(o)
    used = [w for w in phrase.descriptors if w != phrase.head and w not in lemma.split("_")]
    for w in used:
        kept = [o for o in cands if _matches(o, w, world)]
        if kept:
            cands = kept
    sense = None
    if senses or not phrase.unknown:
        try:
            sense = resolve_thing(lemma, kb, sim)
        except MLNError:
            sense = None
    if cands and sense is None:
        sense = cands[0].type
    unknown = phrase.unknown if sense is None and not cands else ()
    if sense is None and not unknown:
        unknown = (phrase.head,)
    return Reference(phrase, lemma, tuple(o.id for o in cands), sense, unknown)


def place_sense(phrase: Phrase, world, kb, sim) -> tuple[str | None, str | None]:
    """``(object id, synset)`` of a place ("the fridge"): the workspace object it names if
    any, and the storage place of the knowledge base it is (:func:`resolve_place`)."""
    from mlnplan.errors import MLNError
    from mlnplan.plans.planner import resolve_place

    ref = resolve(phrase, world, kb, sim)
    if ref.objects:
        oid = ref.objects[0]
        return oid, world.object(oid).type
    try:
        return None, resolve_place(ref.lemma, kb, sim)
    except MLNError:
        return None, None


def spoken(sense: str, tx) -> str:
    """A synset as a word to say (``electric_refrigerator.n.01`` -> "electric refrigerator")."""
    try:
        return tx.sense(sense).lemmas[0].replace("_", " ")
    except Exception:  # noqa: BLE001 - a name to print must never fail a reply
        return sense
