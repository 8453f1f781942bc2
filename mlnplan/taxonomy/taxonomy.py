"""WordNet as a taxonomy: senses, hypernym closure, hyponyms, is-a, similarity, lemmas.

Synsets are named as WordNet/nltk name them (``apple.n.01``); every function takes and returns
names (plain strings) or :class:`Sense` records, so callers never hold nltk objects. Parts of
speech are WordNet's letters: ``n`` noun, ``v`` verb, ``a`` adjective (``s`` satellites are
folded into ``a``), ``r`` adverb.

Queries are answered from the compact index (:mod:`mlnplan.taxonomy.index`, built once into the
cache folder) with nltk's conventions, without importing nltk; only :meth:`Taxonomy.synset`,
which returns an nltk ``Synset``, opens WordNet through nltk. A synset name is resolved as nltk
resolves it (``domestic_dog.n.01`` is ``dog.n.01``), and results use the canonical names.

``is_a(s, c)`` holds when ``c`` is ``s`` or one of its hypernyms (instance hypernyms included);
its graded form :meth:`Taxonomy.is_a_degree` is 1.0 when ``is_a`` holds and the Wu–Palmer
similarity of the two synsets otherwise, so a near miss (``cup.n.01`` vs ``glass.n.02``) is
worth more than an unrelated pair.

Example
-------
>>> tx = taxonomy()                               # doctest: +SKIP
>>> tx.is_a("apple.n.01", "fruit.n.01")           # doctest: +SKIP
True
>>> tx.lowest_common_hypernym("cup.n.01", "glass.n.02")  # doctest: +SKIP
'container.n.01'
"""

from __future__ import annotations

import re
import threading
from dataclasses import dataclass

from mlnplan.errors import UnknownSynsetError
from mlnplan.taxonomy.graph import ROOT, ROOT_NAME, HypernymGraph

POS_LETTERS = ("n", "v", "a", "r")
_SYNSET_NAME = re.compile(r"^.+\.[nvasr]\.\d+$")


@dataclass(frozen=True, slots=True)
class Sense:
    """One WordNet synset, as plain data.

    Parameters
    ----------
    name : str
        ``apple.n.01``.
    pos : str
        ``n``, ``v``, ``a`` or ``r`` (satellite adjectives are ``a``).
    lemmas : tuple of str
        Its lemma names (``("apple",)``), multi-word ones with ``_``.
    definition : str
    lexname : str
        Its lexicographer file (``noun.food``).
    """

    name: str
    pos: str
    lemmas: tuple[str, ...]
    definition: str
    lexname: str


def _pos(p: str | None) -> str | None:
    if p is None:
        return None
    p = p.lower()
    if p == "s":
        return "a"
    if p not in POS_LETTERS:
        raise ValueError(f"unknown part of speech {p!r}; use one of n, v, a, r")
    return p




def _key(word: str) -> str:
    return word.strip().replace(" ", "_")


class Taxonomy:
    """Queries over WordNet 3.0, answered from the compact index.

    Parameters
    ----------
    reader : WordNetIndex or nltk WordNetCorpusReader, optional
        The index to answer from (default: :func:`mlnplan.taxonomy.index.load_index`, opened on
        first use). An nltk reader (as :func:`~mlnplan.taxonomy.wordnet.load_wordnet` returns)
        is kept for :meth:`synset`; the answers still come from the default index.

    Notes
    -----
    Closures, distances and similarities are cached per synset (pair); the caches are the
    reason for a class here. :attr:`touched` collects every synset name a closure or similarity
    looked at, for reporting how much of WordNet a query needed
    (:func:`mlnplan.taxonomy.evidence.taxonomy_evidence` resets it).
    """

    def __init__(self, reader=None):
        from mlnplan.taxonomy.index import WordNetIndex

        self._wn = None
        self._ix = None
        if isinstance(reader, WordNetIndex):
            self._ix = reader
        elif reader is not None:
            self._wn = reader
        self._graph: HypernymGraph | None = None
        self._ids: dict[str, int] = {}
        self._closure_names: dict[int, frozenset[str]] = {}
        self._sense_of: dict[int, Sense] = {}
        self._senses_of: dict[tuple[str, str | None], tuple[Sense, ...]] = {}
        self.touched: set[str] = set()

    # -- plumbing -------------------------------------------------------------------------
    @property
    def index(self):
        """The :class:`~mlnplan.taxonomy.index.WordNetIndex` answering the queries."""
        if self._ix is None:
            from mlnplan.taxonomy.index import load_index

            self._ix = load_index()
        return self._ix

    @property
    def graph(self) -> HypernymGraph:
        if self._graph is None:
            self._graph = HypernymGraph(self.index)
        return self._graph

    def _id(self, name: str) -> int:
        i = self._ids.get(name)
        if i is None:
            if not isinstance(name, str) or not _SYNSET_NAME.match(name):
                raise UnknownSynsetError(f"{name!r} is not a synset name (expected e.g. 'apple.n.01')")
            i = self.index.synset_id(name)
            if i < 0:
                raise UnknownSynsetError(f"WordNet has no synset {name!r}")
            self._ids[name] = i
        return i

    def _names(self, ids) -> frozenset[str]:
        names = self.index.names
        return frozenset(names[i] for i in ids)

    def _synset_ids(self, form: str, pos: str) -> list[int]:
        """nltk's ``synsets(form, pos)`` for one part of speech (morphy, then index order)."""
        ix = self.index
        out: list[int] = []
        for f in ix.morphy(form.lower(), pos):
            out.extend(ix.word_synsets(f, pos))
        return out

    # -- lookup ---------------------------------------------------------------------------
    def synset(self, name: str):
        """The nltk ``Synset`` called ``name``; raises :class:`~mlnplan.errors.UnknownSynsetError`.

        The one method that opens WordNet through nltk (seconds, once per process); every other
        query uses the index.
        """
        self._id(name)
        if self._wn is None:
            from mlnplan.taxonomy.wordnet import load_wordnet

            self._wn = load_wordnet()
        try:
            return self._wn.synset(name)
        except Exception as exc:  # nltk raises WordNetError / ValueError
            raise UnknownSynsetError(f"WordNet has no synset {name!r}") from exc

    def canonical_name(self, name: str) -> str:
        """The synset's own name (``domestic_dog.n.01`` -> ``dog.n.01``); raises
        :class:`~mlnplan.errors.UnknownSynsetError` for a name WordNet does not have."""
        return self.index.names[self._id(name)]

    def has_synset(self, name: str) -> bool:
        try:
            self._id(name)
        except UnknownSynsetError:
            return False
        return True

    def sense(self, name: str) -> Sense:
        """The :class:`Sense` record of a synset name."""
        return self._sense(self._id(name))

    def _sense(self, i: int) -> Sense:
        got = self._sense_of.get(i)
        if got is None:
            ix = self.index
            got = self._sense_of[i] = Sense(
                name=ix.names[i], pos=_pos(ix.pos(i)), lemmas=tuple(ix.lemma_names(i)),
                definition=ix.definition(i), lexname=ix.lexname(i),
            )
        return got

    def senses(self, word: str, *, pos: str | None = None) -> tuple[Sense, ...]:
        """The synsets of a word (any inflected form; spaces or ``_`` for multi-word
        expressions), most frequent first, optionally of one part of speech."""
        p = _pos(pos)
        key = _key(word)
        got = self._senses_of.get((key, p))
        if got is None:
            out, seen = [], set()
            for q in POS_LETTERS if p is None else (p,):
                for i in self._synset_ids(key, q):
                    if i not in seen:
                        seen.add(i)
                        out.append(self._sense(i))
            got = self._senses_of[(key, p)] = tuple(out)
        return got

    def lemmas(self, word: str, *, pos: str | None = None) -> tuple[str, ...]:
        """Base forms of ``word`` that WordNet knows (morphy), for one or every part of speech.

        ``lemmas("eggs", pos="n")`` is ``("egg", "eggs")``: the shorter, regular base form first.
        """
        ix = self.index
        key = _key(word)
        poss = POS_LETTERS if pos is None else (_pos(pos),)
        out: list[str] = []
        for p in poss:
            forms = ix.morphy(key.lower(), p) or (ix.morphy(key, p) if key != key.lower() else [])
            # nltk lists the word itself first when it is a lemma ("eggs" is one, as a
            # rare synonym); a genuine reduction ("eggs" -> "egg") is the better lemma.
            forms.sort(key=lambda f: (f == key.lower(), len(f)))
            for f in forms:
                if f not in out:
                    out.append(f)
        return tuple(out)

    def pos_of(self, word: str) -> frozenset[str]:
        """Parts of speech ``word`` can take according to WordNet (empty if unknown)."""
        key = _key(word).lower()
        return frozenset(p for p in POS_LETTERS if self.index.morphy(key, p))

    def tagged_count(self, word: str, *, pos: str) -> int:
        """How often WordNet's sense-tagged corpus saw ``word`` (any of its lemmas) as ``pos``
        (the ``cntlist`` counts); 0 for untagged words."""
        p = _pos(pos)
        ix = self.index
        total = 0
        for f in self.lemmas(word, pos=p):
            for i in self._synset_ids(f, p):
                for name, count in zip(ix.lemma_names(i), ix.lemma_counts(i)):
                    if name.lower() == f:
                        total += count
        return total

    def is_collocation(self, words, *, pos: str | None = None) -> str | None:
        """The WordNet lemma for a multi-word expression (``["tea", "bags"]`` -> ``tea_bag``),
        or ``None`` when WordNet does not list it."""
        key = "_".join(w.lower() for w in words)
        poss = POS_LETTERS if pos is None else (_pos(pos),)
        for p in poss:
            forms = self.index.morphy(key, p)
            if forms:
                return min(forms, key=len)
        return None

    # -- structure ------------------------------------------------------------------------
    def _closure(self, i: int) -> frozenset[str]:
        got = self._closure_names.get(i)
        if got is None:
            got = self._closure_names[i] = self._names(self.graph.closure(i))
        self.touched |= got
        return got

    def hypernym_closure(self, name: str, *, reflexive: bool = True) -> frozenset[str]:
        """Every hypernym of ``name``, transitively (instance hypernyms included); with
        ``reflexive`` the synset itself too."""
        i = self._id(name)
        c = self._closure(i)
        return c if reflexive else c - {self.index.names[i]}

    def hypernyms(self, name: str) -> tuple[str, ...]:
        """Direct hypernyms, then instance hypernyms (each group in name order)."""
        names = self.index.names
        return tuple(names[h] for h in self.index.hypernyms(self._id(name)))

    def hypernym_paths(self, name: str) -> tuple[tuple[str, ...], ...]:
        """Every path from a root (``entity.n.01`` for nouns) down to ``name``."""
        names = self.index.names
        return tuple(tuple(names[i] for i in p) for p in self.graph.hypernym_paths(self._id(name)))

    def hyponyms(self, name: str, *, depth: int | None = 1) -> frozenset[str]:
        """Hyponyms (and instances) of ``name`` down to ``depth`` levels (``None``: all)."""
        if depth is not None and depth < 0:
            raise ValueError("depth must be >= 0 or None")
        out = self._names(self.graph.hyponyms(self._id(name), depth))
        self.touched |= out
        return out

    def antonyms(self, name: str) -> tuple[str, ...]:
        """Synsets whose lemmas are antonyms of ``name``'s (``switch_on.v.01`` ->
        ``switch_off.v.01``), in name order."""
        names = self.index.names
        return tuple(names[a] for a in self.index.antonyms(self._id(name)))

    def is_a(self, name: str, concept: str) -> bool:
        """True when ``concept`` is ``name`` or one of its hypernyms."""
        c = self._id(concept)
        i = self._id(name)
        self._closure(i)
        return c in self.graph.closure(i)

    def similarity(self, a: str, b: str) -> float:
        """Wu–Palmer similarity in [0, 1] (0.0 across parts of speech that share no root).

        nltk's ``wup_similarity``, with the simulated root of the verb hierarchies when both
        synsets are verbs and without it otherwise.
        """
        i, j = self._id(a), self._id(b)
        self._closure(i)
        self._closure(j)
        pos = self.index.pos_codes
        value = self.graph.wup(i, j, simulate_root=pos[i] == 1 and pos[j] == 1)
        return float(value or 0.0)

    def wup_similarity(self, a: str, b: str, *, simulate_root: bool = True) -> float | None:
        """nltk's ``Synset.wup_similarity(other, simulate_root=...)``, ``None`` when no path."""
        return self.graph.wup(self._id(a), self._id(b), simulate_root=simulate_root)

    def is_a_degree(self, name: str, concept: str) -> float:
        """Graded is-a: 1.0 when :meth:`is_a` holds, else the Wu–Palmer similarity."""
        return 1.0 if self.is_a(name, concept) else self.similarity(name, concept)

    def lowest_common_hypernym(self, a: str, b: str) -> str | None:
        """The deepest synset that is a hypernym of both (``None`` if there is none)."""
        i, j = self._id(a), self._id(b)
        self._closure(i)
        self._closure(j)
        k = self.graph.lowest_common_hypernym(i, j)
        return None if k is None else self.index.names[k]

    def lowest_common_hypernyms(self, a: str, b: str, *, simulate_root: bool = False,
                                use_min_depth: bool = False) -> tuple[str, ...]:
        """nltk's ``Synset.lowest_common_hypernyms``: every deepest common hypernym, by name
        (``*ROOT*`` for the simulated root)."""
        ids = self.graph.lowest_common_hypernyms(self._id(a), self._id(b), simulate_root=simulate_root,
                                                 use_min_depth=use_min_depth)
        names = self.index.names
        return tuple(ROOT_NAME if k == ROOT else names[k] for k in ids)

    def path_length(self, a: str, b: str) -> int | None:
        """Edges on the shortest is-a path between two synsets (via a common hypernym)."""
        return self.graph.shortest_path_distance(self._id(a), self._id(b), simulate_root=False)

    def depth(self, name: str, *, longest: bool = True) -> int:
        """Edges on the longest (or shortest) hypernym path from ``name`` to a root
        (nltk's ``max_depth`` / ``min_depth``)."""
        i = self._id(name)
        return self.index.max_depth[i] if longest else self.index.min_depth[i]

    # -- many at once ---------------------------------------------------------------------
    def is_a_many(self, names, concepts):
        """``is_a`` for every name and concept: a boolean array of shape
        ``(len(names), len(concepts))``.

        Each row costs one (cached) closure and a look-up per hypernym, whatever the number of
        concepts.

        Example
        -------
        >>> tx = taxonomy()                                        # doctest: +SKIP
        >>> tx.is_a_many(["apple.n.01"], ["fruit.n.01", "cup.n.01"]).tolist()  # doctest: +SKIP
        [[True, False]]
        """
        import numpy as np

        rows = [self._id(n) for n in names]
        concepts = list(concepts)
        columns: dict[int, list[int]] = {}
        for j, c in enumerate(concepts):
            columns.setdefault(self._id(c), []).append(j)
        out = np.zeros((len(rows), len(concepts)), dtype=bool)
        for r, i in enumerate(rows):
            self._closure(i)
            for h in self.graph.closure(i):
                cols = columns.get(h)
                if cols is not None:
                    out[r, cols] = True
        return out

    def similarity_many(self, names, concepts):
        """:meth:`similarity` for every name and concept: a float array of shape
        ``(len(names), len(concepts))``."""
        import numpy as np

        names, concepts = list(names), list(concepts)
        out = np.empty((len(names), len(concepts)), dtype=float)
        for r, a in enumerate(names):
            for j, c in enumerate(concepts):
                out[r, j] = self.similarity(a, c)
        return out

    def is_a_degree_many(self, names, concepts):
        """:meth:`is_a_degree` for every name and concept (1.0 where ``is_a`` holds)."""
        import numpy as np

        names, concepts = list(names), list(concepts)
        hard = self.is_a_many(names, concepts)
        out = np.ones(hard.shape, dtype=float)
        for r, j in zip(*np.nonzero(~hard)):
            out[r, j] = self.similarity(names[r], concepts[j])
        return out

    # -- size -----------------------------------------------------------------------------
    def synset_count(self) -> int:
        """Number of synsets in this WordNet (117,659 for 3.0)."""
        return self.index.count


_LOCK = threading.Lock()
_DEFAULT: Taxonomy | None = None


def taxonomy() -> Taxonomy:
    """The process-wide :class:`Taxonomy` over :func:`~mlnplan.taxonomy.index.load_index`."""
    global _DEFAULT
    if _DEFAULT is None:
        with _LOCK:
            if _DEFAULT is None:
                from mlnplan.taxonomy.index import load_index

                _DEFAULT = Taxonomy(load_index())
    return _DEFAULT
