"""The knowledge base: instruction sheets, storage facts and action cores, as one immutable object.

A :class:`KnowledgeBase` holds what the plan model knows: the sheets (howtos with steps, and
facts such as "Keep cheese in the fridge."), the action-core definitions, and what follows from
them — which verb senses and which role fillers were seen with each action core, and where
things are kept (:attr:`KnowledgeBase.storage`). Adding a sheet gives a new knowledge base
(the dialogue adds what it learns with :meth:`KnowledgeBase.with_sheet`).

Example
-------
>>> kb = default_kb()                                        # doctest: +SKIP
>>> [s.title for s in kb.sheets_for("Boiling")][:2]          # doctest: +SKIP
['Boil pasta.', 'Boil water.']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from mlnplan.plans.actioncores import ActionCore, load_actioncores, roles_of
from mlnplan.plans.sheets import Frame, Sheet, load_sheets

#: The action core and roles of a storage fact ("Keep X in Y.").
STORING = "Storing"
STORED_ROLE = "obj_to_be_stored"
PLACE_ROLE = "location"


@dataclass(frozen=True)
class KnowledgeBase:
    """Sheets plus action cores.

    Parameters
    ----------
    sheets : tuple of Sheet
    cores : dict of str to ActionCore
    sources : tuple of str
        Where the sheets were read from (for reports).
    """

    sheets: tuple[Sheet, ...]
    cores: dict = field(repr=False)
    sources: tuple[str, ...] = ()

    # -- changes ---------------------------------------------------------------------------
    def with_sheet(self, sheet: Sheet) -> "KnowledgeBase":
        """A knowledge base that also knows ``sheet``."""
        return KnowledgeBase(self.sheets + (sheet,), self.cores, self.sources)

    def with_sheets(self, sheets) -> "KnowledgeBase":
        return KnowledgeBase(self.sheets + tuple(sheets), self.cores, self.sources)

    def without(self, indices) -> "KnowledgeBase":
        """A knowledge base without the sheets at ``indices`` (leave-one-out evaluation)."""
        drop = set(indices)
        return KnowledgeBase(tuple(s for i, s in enumerate(self.sheets) if i not in drop),
                             self.cores, self.sources)

    # -- views -----------------------------------------------------------------------------
    @cached_property
    def howtos(self) -> tuple[Sheet, ...]:
        """Sheets with steps (procedures)."""
        return tuple(s for s in self.sheets if s.steps)

    @cached_property
    def storage(self) -> tuple[tuple[str, str], ...]:
        """``(thing, place)`` synset pairs of every Storing fact ("Keep cheese in the fridge.")."""
        out = []
        for s in self.sheets:
            for f in (s.frame,) + s.frames:
                if f.core == STORING and f.role(STORED_ROLE) and f.role(PLACE_ROLE):
                    out.append((f.role(STORED_ROLE).sense, f.role(PLACE_ROLE).sense))
        return tuple(dict.fromkeys(out))

    @cached_property
    def places(self) -> tuple[str, ...]:
        """Storage places the facts name, in order of first mention."""
        return tuple(dict.fromkeys(p for _, p in self.storage))

    def sheets_for(self, core: str) -> tuple[Sheet, ...]:
        """Howtos whose title frame has action core ``core``."""
        return tuple(s for s in self.howtos if s.frame.core == core)

    def tasks(self) -> tuple[str, ...]:
        """Distinct titles of the howtos (what the robot knows how to do)."""
        return tuple(dict.fromkeys(s.title for s in self.howtos))

    @cached_property
    def all_frames(self) -> tuple[Frame, ...]:
        return tuple(f for s in self.sheets for f in (s.frame,) + s.frames)

    @cached_property
    def verb_senses(self) -> dict[str, tuple[str, ...]]:
        """Action core -> the verb senses (``action_verb``) seen with it."""
        out: dict[str, dict] = {}
        for f in self.all_frames:
            v = f.role("action_verb")
            if v is not None:
                out.setdefault(f.core, {})[v.sense] = None
        return {c: tuple(v) for c, v in out.items()}

    @cached_property
    def fillers(self) -> dict[str, tuple[str, ...]]:
        """Action core -> the object senses seen in its roles (action_verb excluded)."""
        out: dict[str, dict] = {}
        for f in self.all_frames:
            for _, filler in f.objects:
                out.setdefault(f.core, {})[filler.sense] = None
        return {c: tuple(v) for c, v in out.items()}

    @cached_property
    def title_senses(self) -> dict[str, tuple[str, ...]]:
        """Action core -> the object senses of the howtos' titles with that core (what a known
        procedure of the core is about: "Boil pasta." gives Boiling -> pasta.n.02)."""
        out: dict[str, dict] = {}
        for s in self.howtos:
            for _, filler in s.frame.objects:
                out.setdefault(s.frame.core, {})[filler.sense] = None
        return {c: tuple(v) for c, v in out.items()}

    @cached_property
    def role_fillers(self) -> dict[tuple[str, str], tuple[str, ...]]:
        """(action core, role) -> the senses seen filling it."""
        out: dict[tuple[str, str], dict] = {}
        for f in self.all_frames:
            for r, filler in f.objects:
                out.setdefault((f.core, r), {})[filler.sense] = None
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def known_cores(self) -> tuple[str, ...]:
        """Action cores the sheets use."""
        return tuple(dict.fromkeys(f.core for f in self.all_frames))

    def word_senses(self, sim) -> dict[str, frozenset[str]]:
        """Noun lemma -> senses the sheets give it beyond WordNet's own list for it.

        The knowledge base names some fillers by a more specific synset than any sense of
        the word ("fruit" is edible_fruit.n.01, a hyponym of fruit.n.01): a sense counts
        for a word of the frame's sentence when it is a kind of one of that word's senses.
        """
        key = id(sim)
        cache = self.__dict__.setdefault("_word_senses", {})
        if key in cache:
            return cache[key]
        out: dict[str, set[str]] = {}
        for sheet in self.sheets:
            for lemma, senses in _sheet_word_senses(sheet, sim).items():
                out.setdefault(lemma, set()).update(senses)
        cache[key] = {k: frozenset(v) for k, v in out.items()}
        return cache[key]

    def core(self, name: str) -> ActionCore:
        return self.cores[name]


_SHEET_SENSES: dict = {}   # (id(sim), sheet) -> {lemma: senses}; sheets are immutable values


def _sheet_word_senses(sheet, sim) -> dict[str, frozenset[str]]:
    """One sheet's share of :meth:`KnowledgeBase.word_senses` (memoised per sheet, so the many
    leave-one-out knowledge bases of training and evaluation do not recompute it)."""
    import re

    key = (id(sim), sheet)
    got = _SHEET_SENSES.get(key)
    if got is not None:
        return got
    out: dict[str, set[str]] = {}
    tx = sim.tx
    pairs = [(sheet.title, sheet.frame)] + [(st.sentence, f) for st in sheet.steps
                                           for f in st.frames]
    for sentence, frame in pairs:
        words = re.findall(r"[A-Za-z]+", sentence)
        lemmas = {x for w in words for x in tx.lemmas(w.lower(), pos="n")[:1]}
        # two neighbouring words as a compound ("iced tea": iced_tea, a lemma of ice_tea.n.01)
        lemmas |= {f"{a}_{b}".lower() for a, b in zip(words, words[1:])}
        for _, filler in frame.objects:
            if {x.lower() for x in lemmas} & {n.lower() for n in tx.sense(filler.sense).lemmas}:
                continue  # a word (or two) of the sentence names the filler itself: "tea" in
                # "Make iced tea." is not the iced tea, "iced tea" is
            for w in words:
                for lemma in tx.lemmas(w.lower(), pos="n")[:1]:
                    senses = [x.name for x in tx.senses(lemma, pos="n")]
                    if filler.sense in senses:
                        continue
                    if any(sim.is_a(filler.sense, x) for x in senses[:3]):
                        out.setdefault(lemma, set()).add(filler.sense)
    got = _SHEET_SENSES[key] = {k: frozenset(v) for k, v in out.items()}
    return got


def load_kb(paths=(), *, include_default: bool = True, cores=None,
            derive: bool = True) -> KnowledgeBase:
    """Read sheets from ``paths`` (files or folders), after the bundled ones by default.

    A user knowledge file that does not exist yet is skipped (nothing learned so far).
    ``derive``: give every frame without an ``action_verb`` the verb of its sentence's parse
    (:func:`mlnplan.plans.verbs.derive_verbs`; ``False`` reads the files as written).
    """
    cores = cores if cores is not None else load_actioncores()
    allowed = roles_of(cores)
    sheets: list[Sheet] = []
    sources: list[str] = []
    if include_default:
        from mlnplan.resources import corpus_path

        folder = corpus_path("howtos")
        sheets.extend(load_sheets(folder, roles_of=allowed))
        sources.append(str(folder))
    if isinstance(paths, (str, Path)):
        paths = (paths,)
    for p in paths:
        p = Path(p)
        if not p.exists():
            continue
        sheets.extend(load_sheets(p, roles_of=allowed))
        sources.append(str(p))
    if derive:
        from mlnplan.plans.verbs import derive_verbs
        from mlnplan.taxonomy import taxonomy

        sheets = list(derive_verbs(sheets, taxonomy()))
    return KnowledgeBase(tuple(sheets), cores, tuple(sources))


_DEFAULT: KnowledgeBase | None = None


def default_kb() -> KnowledgeBase:
    """The bundled knowledge base (``corpora/howtos/*.sheets``), read once per process."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_kb()
    return _DEFAULT
