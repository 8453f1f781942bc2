"""Command evidence: which objects of the state a command's words refer to.

A knowledge base may declare *command predicates*, predicates over the state's objects whose
truth comes from the command rather than from the state:

* ``lastMentioned(room)``: the room named by the last word of the command that names a room;
* ``mentions(block)``: some word of the command names the block.

A word names an object when it is related to the object's name — the word a room's colour
predicate names (``roomIsOrange``: "orange") or a block's shape predicate (``shapeStar``: "star"),
in the names the study's participants saw — at least :data:`MIN_RELATEDNESS`, and more than to
any other object of the same class in the state (a word related to two rooms alike names
neither). Relatedness is the language layer's (:func:`mlnplan.language.models.lexical.relatedness_function`):
``"named"`` (the name itself only) or ``"wordnet"``.

Formulas over these predicates and the hypothesis predicates are preferences like any other
(:mod:`mlnplan.rewards.kb`), e.g. ``w asks(h) ^ goalBlockInRoom(h, b, r) ^ mentions(b)``: "a
command that names a block asks to move it"; :func:`command_evidence` gives the atoms a network
is grounded with (:meth:`mlnplan.rewards.hypotheses.HypothesisSpace.with_command`).

Example
-------
>>> from mlnplan.rewards.world import parse_state
>>> s = parse_state("room,3,0,4,4,0 room,0,4,4,8,0 room,1,0,8,4,4 block,4,0,2,2 agent,2,6")
>>> [(a.predicate, a.args) for a, _ in command_evidence("take the chair to the blue room".split(), s,
...                                                     relatedness="named")]
[('lastMentioned', ('room1',)), ('mentions', ('block0',))]
"""

from __future__ import annotations

from typing import Sequence

from mlnplan.logic import GroundAtom
from mlnplan.rewards.world import State, colour_predicate, shape_predicate

__all__ = ["COMMAND_PREDICATES", "MIN_RELATEDNESS", "object_names", "command_evidence"]

#: The command predicates an application computes, with their argument types.
COMMAND_PREDICATES: dict[str, tuple[str, ...]] = {"lastMentioned": ("room",), "mentions": ("block",)}

#: How related a word must be to an object's name to name it: synonyms, lemma parts, a gloss
#: mention and close families (beige and tan, 0.88) name; colours that share only
#: ``chromatic_color`` (0.60) do not.
MIN_RELATEDNESS = 0.85


def object_names(state: State, names=()) -> dict[str, dict[str, str]]:
    """``{"room": {room: colour word}, "block": {block: shape word}}``: each object's name as the
    machine language writes it (``names``: the study's shown predicate names)."""
    from mlnplan.language.models.lexical import named_word

    shown = dict(names)
    objects = state.objects()
    return {"room": {r: named_word(shown.get(p, p)) for r, room in zip(objects["room"], state.rooms)
                     for p in [colour_predicate("room", room.colour)]},
            "block": {b: named_word(shown.get(p, p)) for b, block in zip(objects["block"], state.blocks)
                      for p in [shape_predicate(block.shape)]}}


def _named(word: str, candidates: dict[str, str], related) -> str | None:
    """The object ``word`` names among ``candidates`` (object -> name), or None."""
    scores = {o: related(word, n) for o, n in candidates.items()}
    if not scores:
        return None
    top = max(scores.values())
    best = [o for o, s in scores.items() if s == top]
    return best[0] if top >= MIN_RELATEDNESS and len(best) == 1 else None


def command_evidence(tokens: Sequence[str], state: State, *, names=(), relatedness: str = "wordnet",
                     predicates=tuple(COMMAND_PREDICATES)) -> tuple[tuple[GroundAtom, float], ...]:
    """The true command atoms of ``tokens`` in ``state`` (closed world: the rest are false),
    for the declared command ``predicates``."""
    from mlnplan.language.models.lexical import relatedness_function

    related = relatedness_function(relatedness)
    objs = object_names(state, names)
    last = None
    mentioned: list[str] = []
    for word in tokens:
        room = _named(word, objs["room"], related)
        if room is not None:
            last = room
        block = _named(word, objs["block"], related)
        if block is not None and block not in mentioned:
            mentioned.append(block)
    out = []
    if "lastMentioned" in predicates and last is not None:
        out.append((GroundAtom("lastMentioned", (last,)), 1.0))
    if "mentions" in predicates:
        out += [(GroundAtom("mentions", (b,)), 1.0) for b in mentioned]
    return tuple(out)
