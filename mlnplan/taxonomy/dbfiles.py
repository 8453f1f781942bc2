"""Reading WordNet 3.0's database files (``data.*``, ``index.*``, ``*.exc``, ``cntlist.rev``).

The formats are WordNet's own (``wndb(5WN)``, ``senseidx(5WN)``, ``cntlist(5WN)``); this module
turns them into the plain columns :mod:`mlnplan.taxonomy.index` stores, with the conventions of
nltk's ``WordNetCorpusReader`` (nltk 3.10), so that the index answers as nltk does:

* a synset is named after its first lemma, lower-cased, its part of speech (``s`` for adjective
  satellites) and its position in that lemma's ``index.*`` list; for a satellite the list is the
  lemma's adjective list with the plain adjectives left out (``good.s.01`` is the first
  *satellite* sense of "good");
* a lemma's syntactic marker (``(a)``, ``(p)``, ``(ip)``) is dropped from its name;
* a definition is the gloss with its quoted examples removed and ``"; "`` stripped at both ends;
* only semantic pointers (source/target ``0000``) give hypernyms (``@``, ``@i``) and hyponyms
  (``~``, ``~i``); duplicates are dropped;
* antonyms (``!``) are lexical pointers between lemmas; a synset's antonyms are the synsets of
  its lemmas' antonyms (nltk: ``{a.synset() for l in s.lemmas() for a in l.antonyms()}``);
* a lemma's tagged-sense count is looked up in ``cntlist.rev`` by its sense key
  (``lemma%ss_type:lex_filenum:lex_id:head_word:head_id``, lower case).

Synsets are numbered by name (Python string order, nltk's ``Synset.__lt__``), so "sorted by
name" is "sorted by id" everywhere downstream.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from itertools import accumulate

from mlnplan.errors import WordNetNotFoundError

#: Parts of speech in index order: the four files, then adjective satellites.
POS_ORDER = ("n", "v", "a", "s", "r")
POS_CODE = {p: i for i, p in enumerate(POS_ORDER)}
_FILE_OF = {"n": "noun", "v": "verb", "a": "adj", "r": "adv"}
# ss_type numbers of sense keys (senseidx(5WN)).
_SS_TYPE = {"n": 1, "v": 2, "a": 3, "r": 4, "s": 5}
_MARKER = re.compile(r"(.*?)(\([^()]*\))?$")
_QUOTED = re.compile(r"[\"].*?[\"]")


@dataclass(slots=True)
class ParsedWordNet:
    """WordNet as columns; synset ``i`` is the ``i``-th name in sorted order.

    Attributes
    ----------
    names : list of str
        Synset names, sorted.
    pos, lexfile : list of int
        Part-of-speech code (index into :data:`POS_ORDER`) and lexicographer file number.
    offsets : list of int
        Byte offset of the synset's line in its ``data.*`` file.
    definitions : list of str
    lemma_ptr, lemma_names, lemma_counts
        Synset ``i``'s lemmas are ``lemma_names[lemma_ptr[i]:lemma_ptr[i + 1]]`` (data-file order),
        with their tagged-sense counts.
    hyper_ptr, hyper_idx
        Direct hypernyms then instance hypernyms, each group sorted by name.
    hypo_ptr, hypo_idx
        Direct hyponyms then instance hyponyms, each group sorted by name.
    anto_ptr, anto_idx
        The synsets of the antonyms of the synset's lemmas, sorted by name.
    min_depth, max_depth : list of int
        Shortest and longest hypernym path to a root (nltk's ``min_depth``/``max_depth``).
    words : list of str
        Every lemma of the ``index.*`` files, sorted.
    word_ptr, word_idx : dict of str to list of int
        Per part of speech: word ``k``'s synsets are ``word_idx[p][word_ptr[p][k]:word_ptr[p][k + 1]]``,
        in ``index.*`` order (most frequent first).
    exceptions : dict of str to str
        The text of ``noun.exc``, ``verb.exc``, ``adj.exc``, ``adv.exc`` by part of speech.
    lexnames : tuple of str
    """

    names: list
    pos: list
    lexfile: list
    offsets: list
    definitions: list
    lemma_ptr: list
    lemma_names: list
    lemma_counts: list
    hyper_ptr: list
    hyper_idx: list
    hypo_ptr: list
    hypo_idx: list
    anto_ptr: list
    anto_idx: list
    min_depth: list
    max_depth: list
    words: list
    word_ptr: dict
    word_idx: dict
    exceptions: dict
    lexnames: tuple


def _text(files, name: str) -> str:
    return files.read_bytes(name).decode("utf-8")


def _read_index(files, suffix: str, where: str) -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for lineno, line in enumerate(_text(files, f"index.{suffix}").splitlines(), start=1):
        if not line or line.startswith(" "):
            continue  # the licence header
        t = line.split()
        try:
            lemma, n_synsets, n_pointers = t[0], int(t[2]), int(t[3])
            k = 4 + n_pointers
            n_senses = int(t[k])
            if n_senses != n_synsets or n_synsets <= 0:
                raise ValueError("sense count does not match synset count")
            offsets = [int(x) for x in t[k + 2:k + 2 + n_synsets]]
            if len(offsets) != n_synsets:
                raise ValueError("line is short")
        except (IndexError, ValueError) as exc:
            raise WordNetNotFoundError(f"{where}/index.{suffix}:{lineno}: not a WordNet index line ({exc})") from exc
        out[lemma] = offsets
    return out


def _read_data(files, suffix: str, where: str):
    """Yield (offset, lexfile, ss_type, [(lemma, lex_id)], {symbol: [(pos, offset)]}, definition)."""
    keep = ("@", "@i", "~", "~i", "&")
    for lineno, line in enumerate(_text(files, f"data.{suffix}").splitlines(), start=1):
        if not line or line.startswith("  "):
            continue
        try:
            columns, gloss = line.strip().split("|")
            t = columns.split()
            offset, lexfile, ss_type = int(t[0]), int(t[1]), t[2]
            n_words = int(t[3], 16)
            lemmas = []
            for k in range(n_words):
                name = t[4 + 2 * k]
                if name.endswith(")"):
                    name = _MARKER.match(name).group(1)
                lemmas.append((name, int(t[5 + 2 * k], 16)))
            i = 4 + 2 * n_words
            n_pointers = int(t[i])
            if len(t) < i + 1 + 4 * n_pointers:
                raise IndexError("fewer pointers than announced")
            pointers: dict[str, list[tuple[str, int]]] = {}
            for j in range(i + 1, i + 1 + 4 * n_pointers, 4):
                symbol = t[j]
                if (symbol in keep and t[j + 3] == "0000") or symbol == "!":
                    pointers.setdefault(symbol, []).append((t[j + 2], int(t[j + 1])))
        except (IndexError, ValueError) as exc:
            raise WordNetNotFoundError(f"{where}/data.{suffix}:{lineno}: not a WordNet data line ({exc})") from exc
        definition = _QUOTED.sub("", gloss).strip().strip("; ")
        yield offset, lexfile, ss_type, lemmas, pointers, definition


def _read_counts(files) -> dict[str, int]:
    """Sense key -> tagged count, from ``cntlist.rev`` (else ``index.sense``'s tag_cnt column)."""
    out: dict[str, int] = {}
    if files.has("cntlist.rev"):
        for line in _text(files, "cntlist.rev").splitlines():
            t = line.split()
            if len(t) == 3:
                out[t[0]] = int(t[2])
    elif files.has("index.sense"):
        for line in _text(files, "index.sense").splitlines():
            t = line.split()
            if len(t) == 4:
                out[t[0]] = int(t[3])
    return out


def _read_lexnames(files, default: tuple[str, ...]) -> tuple[str, ...]:
    if not files.has("lexnames"):
        return default
    names = []
    for i, line in enumerate(_text(files, "lexnames").splitlines()):
        num, name, _ = line.split()
        if int(num) != i:
            raise WordNetNotFoundError(f"{files.describe()}/lexnames:{i + 1}: expected number {i:02d}")
        names.append(name)
    return tuple(names)


def parse_database(files, *, lexnames: tuple[str, ...]) -> ParsedWordNet:
    """Read every database file of ``files`` (a :class:`~mlnplan.taxonomy.wordnet.WordNetFiles`).

    Parameters
    ----------
    files : WordNetFiles
        Where the files are.
    lexnames : tuple of str
        The lexicographer file names to use when the source has no ``lexnames`` file.

    Returns
    -------
    ParsedWordNet

    Raises
    ------
    WordNetNotFoundError
        On a file that is not in WordNet's format (file, line and what is wrong).
    """
    where = files.describe()
    lexnames = _read_lexnames(files, lexnames)
    index = {p: _read_index(files, _FILE_OF[p], where) for p in ("n", "v", "a", "r")}

    # (file pos, offset) -> record; file pos folds satellites into "a".
    records: dict[tuple[str, int], tuple] = {}
    for p in ("n", "v", "a", "r"):
        for rec in _read_data(files, _FILE_OF[p], where):
            records[(p, rec[0])] = rec
    satellites = {off for (p, off), rec in records.items() if rec[2] == "s"}
    index["s"] = {w: [o for o in offs if o in satellites] for w, offs in index["a"].items()}

    def name_of(rec) -> str:
        first = rec[3][0][0].lower()
        ss_type = rec[2]
        try:
            k = index[ss_type][first].index(rec[0])
        except (KeyError, ValueError) as exc:
            raise WordNetNotFoundError(
                f"{where}: synset {rec[0]:08d} ({ss_type}) is not listed under its first lemma {first!r}"
            ) from exc
        return f"{first}.{ss_type}.{k + 1:02d}"

    keyed = sorted(((name_of(rec), key) for key, rec in records.items()))
    names = [n for n, _ in keyed]
    if len(set(names)) != len(names):
        raise WordNetNotFoundError(f"{where}: two synsets have the same name")
    ident = {key: i for i, (_, key) in enumerate(keyed)}

    def targets(rec, symbol) -> list[int]:
        found = rec[4].get(symbol)
        if not found:
            return []
        try:
            # a pointer names its target's file: "s" (a satellite) is in data.adj
            return sorted({ident[("a" if p == "s" else p, off)] for p, off in found})
        except KeyError as exc:
            raise WordNetNotFoundError(f"{where}: synset {rec[0]:08d} points to a missing synset {exc}") from exc

    counts = _read_counts(files)
    pos, lexfile, offsets, definitions = [], [], [], []
    lemma_ptr, lemma_names, lemma_counts = [0], [], []
    hyper_ptr, hyper_idx, hypo_ptr, hypo_idx = [0], [], [0], []
    anto_ptr, anto_idx = [0], []
    for _, key in keyed:
        rec = records[key]
        offset, lex, ss_type, lemmas, _, definition = rec
        pos.append(POS_CODE[ss_type])
        lexfile.append(lex)
        offsets.append(offset)
        definitions.append(definition)
        if ss_type == "s":
            head = records[("a", rec[4]["&"][0][1])]
            head_name, head_id = head[3][0][0], f"{head[3][0][1]:02d}"
        else:
            head_name = head_id = ""
        for name, lex_id in lemmas:
            sense_key = f"{name}%{_SS_TYPE[ss_type]}:{lex:02d}:{lex_id:02d}:{head_name}:{head_id}".lower()
            lemma_names.append(name)
            lemma_counts.append(counts.get(sense_key, 0))
        lemma_ptr.append(len(lemma_names))
        hyper_idx.extend(targets(rec, "@") + targets(rec, "@i"))
        hyper_ptr.append(len(hyper_idx))
        hypo_idx.extend(targets(rec, "~") + targets(rec, "~i"))
        hypo_ptr.append(len(hypo_idx))
        anto_idx.extend(targets(rec, "!"))
        anto_ptr.append(len(anto_idx))

    min_depth, max_depth = _depths(names, hyper_ptr, hyper_idx, where)

    words = sorted(set().union(*(index[p] for p in ("n", "v", "a", "r"))))
    row = {w: k for k, w in enumerate(words)}
    word_ptr: dict[str, list[int]] = {}
    word_idx: dict[str, list[int]] = {}
    file_pos = {"n": "n", "v": "v", "a": "a", "s": "a", "r": "r"}
    for p in POS_ORDER:
        table, fp = index[p], file_pos[p]
        sizes = [0] * (len(words) + 1)
        idx = []
        for w in sorted(table):
            offs = table[w]
            sizes[row[w] + 1] = len(offs)
            idx.extend([ident[(fp, off)] for off in offs])
        word_ptr[p], word_idx[p] = list(accumulate(sizes)), idx

    exceptions = {p: _text(files, f"{_FILE_OF[p]}.exc") for p in ("n", "v", "a", "r")}
    return ParsedWordNet(
        names=names, pos=pos, lexfile=lexfile, offsets=offsets, definitions=definitions,
        lemma_ptr=lemma_ptr, lemma_names=lemma_names, lemma_counts=lemma_counts,
        hyper_ptr=hyper_ptr, hyper_idx=hyper_idx, hypo_ptr=hypo_ptr, hypo_idx=hypo_idx,
        anto_ptr=anto_ptr, anto_idx=anto_idx, min_depth=min_depth, max_depth=max_depth, words=words, word_ptr=word_ptr,
        word_idx=word_idx, exceptions=exceptions, lexnames=lexnames,
    )


def _depths(names, ptr, idx, where) -> tuple[list[int], list[int]]:
    """Shortest and longest hypernym-path length to a root for every synset.

    Iterative (a depth-first post-order), so a cycle is reported instead of recursing forever;
    nltk refuses cyclic hypernym graphs too.
    """
    n = len(names)
    lo = [-1] * n
    hi = [-1] * n
    state = [0] * n  # 0 new, 1 on the stack, 2 done
    for start in range(n):
        if state[start]:
            continue
        stack = [start]
        while stack:
            s = stack[-1]
            if state[s] == 0:
                state[s] = 1
                for h in idx[ptr[s]:ptr[s + 1]]:
                    if state[h] == 1:
                        raise WordNetNotFoundError(f"{where}: the hypernyms of {names[h]} form a cycle")
                    if state[h] == 0:
                        stack.append(h)
                continue
            stack.pop()
            if state[s] == 2:
                continue
            hs = idx[ptr[s]:ptr[s + 1]]
            if hs:
                lo[s] = 1 + min(lo[h] for h in hs)
                hi[s] = 1 + max(hi[h] for h in hs)
            else:
                lo[s] = hi[s] = 0
            state[s] = 2
    return lo, hi
