"""Lexical backoff for words a model never saw: a machine word names an English word.

Machine-language words are written in camelCase (``roomIsOrange``, ``shapeStar``,
``agentInRoom``); the last part, lower-cased, is the English word the machine word *names*
(``orange``, ``star``, ``room``). A model trained on one study meets, in another, machine words
it never saw (the room the other study's participants saw as teal) and English words it never
saw ("teal"). Without a backoff every such pair has the same probability, so the word says
nothing. With backoff weight ``λ`` (``lexical``), a pair where the machine word or the English
word was never seen in training gets

    t'(e | f) = λ [e is the word f names] + (1 - λ) / |V|

instead of ``1 / |V|`` (English words never seen, which the models skip otherwise, are scored
too: a factor that is the same for every candidate that names none of them). Pairs of seen words keep their
trained ``t(e | f)``; within one study (leave-one-out) almost every pair is seen, so the
backoff only matters across studies.

With ``relatedness="wordnet"`` the indicator ``[e is the word f names]`` becomes WordNet
relatedness ``r(e, n_f)`` in [0, 1] (:func:`mlnplan.taxonomy.relatedness.word_relatedness`:
"beige" and "tan", "green" and "teal"), and a word backs off only to the machine word(s) it is
most related to among the machine words of the call: ``λ r [r = max]``. With the default
``"named"`` (r is the indicator) this is the formula above.

Example
-------
>>> named_word("roomIsOrange"), named_word("shapeStar"), named_word("agentInRoom"), named_word("room")
('orange', 'star', 'room', 'room')
"""

from __future__ import annotations

import re
from typing import Callable, Sequence

import numpy as np

__all__ = ["named_word", "lexical_table", "relatedness_function", "RELATEDNESS"]

_PARTS = re.compile(r"[A-Z]?[a-z0-9]+|[A-Z]+(?![a-z])")


def named_word(machine_word: str) -> str:
    """The English word a camelCase machine word names: its last part, lower-cased."""
    parts = _PARTS.findall(machine_word)
    return parts[-1].lower() if parts else machine_word.lower()


def _named(e: str, word: str) -> float:
    return 1.0 if e == word else 0.0


def relatedness_function(name: str) -> Callable[[str, str], float]:
    """The relatedness ``(english word, named word) -> [0, 1]`` a backoff of this name uses:
    ``"named"``, 1 for the named word itself and 0 otherwise; ``"wordnet"``, WordNet
    relatedness (:func:`mlnplan.taxonomy.relatedness.word_relatedness`, cached)."""
    if name == "named":
        return _named
    if name == "wordnet":
        from mlnplan.taxonomy.relatedness import word_relatedness

        return word_relatedness
    raise ValueError(f"relatedness must be one of {', '.join(RELATEDNESS)}, not {name!r}")


#: The relatedness measures of the backoff (:func:`relatedness_function`).
RELATEDNESS: tuple[str, ...] = ("named", "wordnet")


def lexical_table(t: np.ndarray, e_index: dict, f_index: dict, tokens: Sequence[str],
                  machines: Sequence[Sequence[str]], lam: float, related: Callable[[str, str], float] = _named):
    """The word-probability columns a command needs, with the backoff.

    Returns ``(js, table, row_of)``: the command positions scored (all of them),
    ``table[row, k]`` the probability of the word at
    ``js[k]`` given machine row ``row`` (the rows of ``t``, then one per machine word never
    seen), and ``row_of`` mapping every machine word of ``machines`` to its row.
    """
    ve = t.shape[1]
    unseen_f = sorted({tok for m in machines for tok in m if tok not in f_index})
    row_of = dict(f_index)
    for k, tok in enumerate(unseen_f):
        row_of[tok] = t.shape[0] + k
    # every position: an unseen word that no candidate names scores (1 - λ) / |V| under every
    # candidate, so the scores of different calls stay comparable
    js = list(range(len(tokens)))
    words = [tokens[j] for j in js]
    base = (1.0 - lam) / ve
    table = np.empty((t.shape[0] + len(unseen_f), len(js)))
    names = [None] * t.shape[0]
    for tok, i in f_index.items():
        names[i] = named_word(tok)
    # the named words of this call's machine words: a word backs off to the one(s) it is most
    # related to among them (a graded relatedness would otherwise spread its mass over every
    # machine word it is faintly related to)
    candidates = sorted({named_word(tok) for m in machines for tok in m})
    for k, w in enumerate(words):
        rel = {n: related(w, n) for n in candidates}
        top = max(rel.values(), default=0.0)

        def backoff(n, w=w, rel=rel, top=top):
            r = rel[n] if n in rel else related(w, n)
            return base + (lam * r if r > 0 and r >= top else 0.0)

        e = e_index.get(w)
        if e is not None:
            table[: t.shape[0], k] = t[:, e]
        else:
            table[: t.shape[0], k] = [backoff(n) for n in names]
        table[t.shape[0]:, k] = [backoff(named_word(tok)) for tok in unseen_f]
    return np.array(js, dtype=np.int64), table, row_of
