"""How related two English words are, from WordNet alone: a graded score in [0, 1].

Used by the language models' lexical backoff (:mod:`mlnplan.language.models.lexical`) to relate
a word a model never saw with the word a machine word names ("beige" with ``roomIsTan``). Two
words are compared sense by sense, only between senses of the same lexicographer file (a colour
with a colour, an artifact with an artifact) and only among each word's three most frequent
senses per part of speech (WordNet lists senses by frequency), so rare senses do not count
("go" and "green" are both street names of drugs). A pair
of senses scores

* 1 when they are one synset (synonyms: "cyan" and "teal"), or when one word is a part of a
  lemma of the other's sense ("blue" in ``blue_green``, a lemma of teal);
* 0.9 when one word occurs in the other's definition ("red" in orange's "any of a range of colors
  between red and yellow"): related, but less than the word itself or a synonym ("blue" is
  defined as "between green and violet", and must not name a green room as well as a blue one);
* else, for nouns, the information content of their lowest common hypernym, intrinsic (from the
  number of its hyponyms, Seco et al. 2004: ``1 - log(hyponyms + 1) / log(N)``, N the number of
  noun synsets): "beige" and "tan" meet at ``light_brown`` (0.88), "red" and "teal" only at
  ``chromatic_color`` (0.60), "chair" and "star" at ``entity`` (0).

The score of two words is the best over their sense pairs; a word scores 1 with itself. Nothing
here knows a data set: it is WordNet's hierarchy, lemmas and glosses.

Example
-------
>>> from mlnplan.taxonomy import wordnet_available
>>> not wordnet_available() or word_relatedness("beige", "tan") > word_relatedness("beige", "teal")
True
"""

from __future__ import annotations

import functools
import math
import re

__all__ = ["word_relatedness"]

_WORD = re.compile(r"[a-z]+")
_POS = ("n", "a")  # nouns, adjectives (satellites included)
_SENSES = 3        # a word's most frequent senses per part of speech (WordNet lists them first)
_GLOSS = 0.9       # a word in the other's definition: related, but less than a synonym


def _taxonomy():
    from mlnplan.taxonomy import taxonomy

    return taxonomy()


@functools.lru_cache(maxsize=4096)
def _senses(word: str) -> tuple:
    tx = _taxonomy()
    out = []
    for pos in _POS:
        for s in tx.senses(word, pos=pos)[:_SENSES]:
            lemma_parts = frozenset(p for lemma in s.lemmas for p in re.split(r"[_\- ]", lemma.lower()) if p)
            gloss = frozenset(_WORD.findall(s.definition.lower()))
            out.append((s.name, s.pos, s.lexname, lemma_parts, gloss))
    return tuple(out)


@functools.lru_cache(maxsize=1)
def _noun_count() -> int:
    return len(_taxonomy().hyponyms("entity.n.01", depth=None)) + 1


@functools.lru_cache(maxsize=65536)
def _ic(name: str) -> float:
    """Intrinsic information content of a noun synset."""
    hypo = len(_taxonomy().hyponyms(name, depth=None))
    return 1.0 - math.log(hypo + 1) / math.log(_noun_count())


@functools.lru_cache(maxsize=262144)
def _lcs_ic(a: str, b: str) -> float:
    lcs = _taxonomy().lowest_common_hypernym(a, b)
    return 0.0 if lcs is None else _ic(lcs)


@functools.lru_cache(maxsize=262144)
def word_relatedness(a: str, b: str) -> float:
    """Relatedness of two English words in [0, 1] (module docstring); 0 when either has no
    noun or adjective sense in WordNet, 1 for the same word."""
    a, b = a.lower(), b.lower()
    if a == b:
        return 1.0
    best = 0.0
    sa, sb = _senses(a), _senses(b)
    for name_a, pos_a, lex_a, lemmas_a, gloss_a in sa:
        for name_b, pos_b, lex_b, lemmas_b, gloss_b in sb:
            if lex_a != lex_b:
                continue
            if name_a == name_b or a in lemmas_b or b in lemmas_a:
                return 1.0
            if a in gloss_b or b in gloss_a:
                best = max(best, _GLOSS)
            if pos_a == "n" and pos_b == "n":
                best = max(best, _lcs_ic(name_a, name_b))
    return best
