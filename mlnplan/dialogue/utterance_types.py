"""What one turn of the dialogue said, as frozen data (built by :mod:`.utterance`).

A turn is one of: an :class:`Instruction` (for the plan system), a :class:`Fact` about the
workspace or about where things are kept, a :class:`Want` (what the person wants: an answer to
"What do you want for breakfast?"), a :class:`Question`, a :class:`Command` (``:world``, ...),
:class:`Empty`, or :class:`Unreadable` (with the reason).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Place:
    """A prepositional phrase: ``in the fridge``."""

    preposition: str
    phrase: "Phrase"


@dataclass(frozen=True, slots=True)
class Phrase:
    """A noun phrase as said: ``the box on the left``.

    ``head`` and ``modifiers`` are lemmas (``box``; ``orange`` of "orange juice");
    ``place`` is an attached prepositional phrase; ``unknown`` lists the words neither WordNet
    nor the closed-class list knows.
    """

    text: str
    head: str
    modifiers: tuple[str, ...] = ()
    determiner: str | None = None
    place: Place | None = None
    unknown: tuple[str, ...] = ()

    @property
    def descriptors(self) -> tuple[str, ...]:
        """Words that tell one object from another: modifiers and the attached place's words."""
        out = list(self.modifiers)
        if self.place is not None:
            out += [self.place.phrase.head, *self.place.phrase.modifiers]
        return tuple(out)


@dataclass(frozen=True, slots=True)
class Instruction:
    """An imperative sentence (or several) for plan inference."""

    text: str


@dataclass(frozen=True, slots=True)
class Fact:
    """A statement about the workspace or the household.

    ``kind``: ``property`` ("the box is empty"), ``location`` ("the milk is (not) in the
    fridge"), ``storage`` ("the jam is kept in the fridge"), ``absent`` ("there is no glass"),
    ``present`` ("there is an apple on the table").
    """

    kind: str
    subject: Phrase
    negated: bool = False
    properties: tuple[str, ...] = ()
    place: Place | None = None


@dataclass(frozen=True, slots=True)
class Want:
    """Things the person wants ("I want cereal and a fruit"; ``explicit`` false for a bare
    list "cereal and a fruit")."""

    items: tuple[Phrase, ...]
    explicit: bool = True


@dataclass(frozen=True, slots=True)
class Question:
    """A question; ``kind`` is ``where``, ``abilities``, ``see``, ``what``, ``see_thing``,
    ``how``, ``can`` or ``why``; ``rest`` the instruction of "how do I ..." / "can you ..."."""

    kind: str
    phrase: Phrase | None = None
    rest: str | None = None
    place: Place | None = None


@dataclass(frozen=True, slots=True)
class Command:
    """A ``:command`` line: its name (without the colon) and its words."""

    name: str
    args: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Empty:
    """A line with nothing on it."""


@dataclass(frozen=True, slots=True)
class Unreadable:
    """A line that is none of the above, with why (for a helpful reply)."""

    text: str
    reason: str
    unknown: tuple[str, ...] = ()


Utterance = Instruction | Fact | Want | Question | Command | Empty | Unreadable
