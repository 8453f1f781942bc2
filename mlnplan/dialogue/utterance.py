"""Reading one turn: command, question, fact, want, or instruction.

The words are looked up in mlnplan's lexicon (WordNet plus the closed-class list of
:mod:`mlnplan.language.lexicon`) and parsed with ``grammars/dialogue.lark`` (questions, facts,
wants); a line that grammar rejects, and a bare list of nouns that also reads as an imperative
("boil water"), is an :class:`Instruction` for the plan system, whose own parser
(:func:`mlnplan.language.parse_instruction`) decides whether it is one.

Example
-------
>>> read_utterance(":world add apple")
Command(name='world', args=('add', 'apple'))
>>> read_utterance("the milk is not in the fridge")          # doctest: +SKIP
Fact(kind='location', subject=Phrase(text='the milk', head='milk', ...), negated=True, ...)
"""

from __future__ import annotations

import re
import threading

from mlnplan.dialogue.utterance_types import (Command, Empty, Fact, Instruction, Phrase, Place,
                                              Question, Unreadable, Want)

#: Longest line read at all, in characters, and longest sentence parsed, in words: the
#: Earley parsers are cubic in the length, and nobody says 60 words in one breath.
MAX_CHARS = 2000
MAX_WORDS = 60

#: Dialogue words and the name the grammar knows them by.
KEYWORDS = {
    "is": "be", "are": "be", "am": "be", "was": "be", "were": "be", "be": "be",
    "not": "not", "no": "no", "there": "there", "where": "where", "what": "what",
    "how": "how", "why": "why", "do": "do", "does": "do", "did": "do", "can": "can",
    "could": "can", "you": "you", "i": "i", "we": "i", "know": "know", "see": "see",
    "find": "find", "want": "want", "need": "want", "like": "want", "would": "would",
    "kept": "kept", "stored": "kept", "to": "to", "keep": "keep", "store": "keep",
}
#: Dialogue words that are ordinary words too ("a can of beans"): they keep their categories.
CONTENT_KEYWORDS = frozenset({"can", "see", "find", "know", "want", "need", "like", "kept",
                              "stored", "to", "no", "keep", "store"})
#: Contractions, spelled out before parsing.
CONTRACTIONS = {
    "isn't": "is not", "aren't": "are not", "wasn't": "was not", "don't": "do not",
    "doesn't": "does not", "didn't": "did not", "can't": "can not", "cannot": "can not",
    "couldn't": "could not", "i'd": "i would", "we'd": "we would", "i'm": "i am",
    "what's": "what is", "where's": "where is", "there's": "there is", "it's": "it is",
    "that's": "that is", "here's": "here is",
}
_QUESTION_KINDS = {"where_q": "where", "abilities_q": "abilities", "see_q": "see",
                   "what_q": "what", "see_np_q": "see_thing", "how_q": "how", "can_q": "can",
                   "why_q": "why"}

_PARSER = None
_LEXICON = None
_LOCK = threading.Lock()


def _parser():
    global _PARSER
    with _LOCK:
        if _PARSER is None:
            import lark

            from mlnplan.resources import grammar_text

            _PARSER = lark.Lark(grammar_text("dialogue.lark"), parser="earley",
                                lexer="dynamic", ambiguity="resolve", start="start")
    return _PARSER


def _lexicon():
    global _LEXICON
    with _LOCK:
        if _LEXICON is None:
            from mlnplan.language.lexicon import Lexicon
            from mlnplan.taxonomy.taxonomy import taxonomy

            _LEXICON = Lexicon(taxonomy())
    return _LEXICON


def _expand(text: str) -> str:
    def sub(m):
        word = m.group(0)
        low = word.lower().replace("’", "'")
        return CONTRACTIONS.get(low, word)

    return re.sub(r"[^\W\d_]+['’][^\W\d_]+", sub, text)


class _Tokens:
    """The words of a line with their lexicon entries and their encoding for the grammar."""

    def __init__(self, text: str, lexicon):
        from mlnplan.language.instructions import split_words

        self.text = text
        self.words = split_words(text)
        self.entries = [lexicon.lookup(w) for w, _, _ in self.words]

    def encode(self) -> str:
        pieces = []
        for i, ((word, _, _), entry) in enumerate(zip(self.words, self.entries), start=1):
            low = word.lower()
            kw = KEYWORDS.get(low)
            if kw is None:
                pieces.append(f"{entry.code()}_{i}")
            elif low in CONTENT_KEYWORDS:
                pieces.append(f"{entry.code()}.{kw}_{i}")
            else:
                pieces.append(f".{kw}_{i}")
        return " ".join(pieces)

    def word(self, i: int) -> str:
        return self.words[i - 1][0]

    def lemma(self, i: int, category: str) -> str:
        return self.entries[i - 1].lemma(category)

    def known(self, i: int) -> bool:
        return self.entries[i - 1].known

    def span(self, first: int, last: int) -> str:
        return self.text[self.words[first - 1][1]:self.words[last - 1][2]]


def read_utterance(text: str, *, lexicon=None) -> "Command | Empty | Fact | Instruction | Question | Unreadable | Want":
    """What kind of turn ``text`` is, with its parts (see :mod:`.utterance_types`).

    Never raises for any string: a line that cannot be read is :class:`Unreadable` with the
    reason.
    """
    line = " ".join(str(text).split())
    if not line:
        return Empty()
    if line.startswith(":"):
        words = line[1:].split()
        return Command(words[0].lower() if words else "", tuple(words[1:]))
    if len(line) > MAX_CHARS:
        return Unreadable(line[:80] + "...", f"that line has {len(line):,} characters; I read "
                          f"at most {MAX_CHARS:,} (one instruction, question or fact at a time)")
    expanded = _expand(line)
    toks = _Tokens(expanded, lexicon if lexicon is not None else _lexicon())
    if not toks.words:
        return Unreadable(line, "there are no words in it")
    if len(toks.words) > MAX_WORDS:
        return Unreadable(line[:80] + ("..." if len(line) > 80 else ""),
                          f"that sentence has {len(toks.words)} words; I read at most "
                          f"{MAX_WORDS} (say it in shorter sentences)")
    tree = _parse(toks)
    if tree is None:
        return Instruction(line)
    out = _Builder(toks).build(tree)
    if isinstance(out, Want) and not out.explicit:
        out = _Listing(line, out)
    return out


def _parse(toks: _Tokens):
    import lark

    try:
        return _parser().parse(toks.encode())
    except lark.exceptions.LarkError:
        return None


class _Listing(Want):
    """A bare list of nouns ("cereal and a fruit"): a :class:`Want` that may also read as an
    instruction ("boil water" lists two nouns too); ``text`` keeps the line for that."""

    __slots__ = ("text",)

    def __init__(self, text: str, want: Want):
        object.__setattr__(self, "items", want.items)
        object.__setattr__(self, "explicit", False)
        object.__setattr__(self, "text", text)

    def __repr__(self) -> str:
        return f"Want(items={self.items!r}, explicit=False)"


def listing_text(want: Want) -> str | None:
    """The line of a bare list of nouns (to try it as an instruction), else ``None``."""
    return getattr(want, "text", None)


class _Builder:
    """The dialogue grammar's tree as :mod:`.utterance_types` records."""

    def __init__(self, toks: _Tokens):
        self.toks = toks

    @staticmethod
    def _index(tok) -> int:
        return int(str(tok).rsplit("_", 1)[1])

    def _indices(self, tree) -> list[int]:
        import lark

        out = []
        for node in ([tree] if isinstance(tree, lark.Token) else tree.iter_subtrees_topdown()):
            if isinstance(node, lark.Token):
                out.append(self._index(node))
                continue
            out.extend(self._index(c) for c in node.children if isinstance(c, lark.Token))
        return sorted(set(out))

    def _word_index(self, tree) -> int:
        return self._indices(tree)[0]

    def build(self, tree):
        node = tree.children[0]
        name = node.data
        kids = [c for c in node.children if hasattr(c, "data")]
        tokens = [str(c.type) for c in node.children if not hasattr(c, "data")]
        if name in _QUESTION_KINDS:
            kind = _QUESTION_KINDS[name]
            phrase = next((self.phrase(k) for k in kids if k.data == "np"), None)
            place = next((self.place(k) for k in kids if k.data == "place"), None)
            rest = next((self.rest(k) for k in kids if k.data == "rest"), None)
            return Question(kind, phrase, rest, place)
        if name == "want":
            nps = next(k for k in kids if k.data == "nps")
            return Want(tuple(self.phrase(k) for k in nps.children if hasattr(k, "data")), True)
        if name == "listing":
            nps = next(k for k in kids if k.data == "nps")
            return Want(tuple(self.phrase(k) for k in nps.children if hasattr(k, "data")), False)
        subject = next((self.phrase(k) for k in kids if k.data == "np"), None)
        place = next((self.place(k) for k in kids if k.data == "place"), None)
        negated = "NOT" in tokens or "NO" in tokens
        kind = name.removesuffix("_fact")
        props: tuple[str, ...] = ()
        if kind == "property":
            adjs = next(k for k in kids if k.data == "adjectives")
            props = tuple(self._adjective(a) for a in adjs.children if hasattr(a, "data"))
        return Fact(kind, subject, negated, props, place)

    def rest(self, tree) -> str:
        idx = self._indices(tree)
        return self.toks.span(idx[0], idx[-1])

    def _adjective(self, tree) -> str:
        i = self._word_index(tree)
        return self.toks.lemma(i, "ADJ").lower()

    def place(self, tree) -> Place:
        prep, np = [c for c in tree.children if hasattr(c, "data")]
        return Place(self.toks.word(self._word_index(prep)).lower(), self.phrase(np))

    def phrase(self, tree) -> Phrase:
        import lark

        det = None
        mods: list[str] = []
        head = ""
        place = None
        unknown: list[str] = []
        for c in tree.children:
            if isinstance(c, lark.Token):
                if c.type == "DET":
                    det = self.toks.word(self._index(c)).lower()
                continue
            if c.data == "modifier":
                i = self._word_index(c)
                cat = "NOUN" if c.children[0].data == "noun" else "ADJ"
                mods.append(self.toks.lemma(i, cat).lower())
            elif c.data == "head":
                i = self._word_index(c)
                head = self.toks.lemma(i, "NOUN").lower()
            elif c.data == "pp":
                prep, np = [k for k in c.children if hasattr(k, "data")]
                place = Place(self.toks.word(self._word_index(prep)).lower(), self.phrase(np))
        own = [i for i in self._indices(tree)]
        if place is not None:
            inner = set(self._indices(next(k for k in tree.children
                                           if hasattr(k, "data") and k.data == "pp")))
            own = [i for i in own if i not in inner]
        unknown = [self.toks.word(i) for i in own if not self.toks.known(i)]
        idx = self._indices(tree)
        return Phrase(self.toks.span(idx[0], idx[-1]), head, tuple(mods), det, place,
                      tuple(unknown))
