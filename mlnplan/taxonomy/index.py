"""A compact, memory-mapped index of WordNet 3.0, built once into the cache folder.

Opening WordNet through nltk parses every index file into Python objects (seconds, every
process). This index is built once from the database files (:mod:`mlnplan.taxonomy.dbfiles`)
into ``<cache>/wordnet/index-v<FORMAT>.bin`` (``<cache>`` as in
:func:`mlnplan.taxonomy.wordnet.cache_root`) and afterwards opened with ``mmap``: nothing is
read until a query touches it, and no query imports nltk.

File layout (native byte order, recorded in the header)::

    b"MLNPWNIX"  u64 header length  header (JSON)  padding  section, section, ...

The header holds the format version, the byte order, the source files' fingerprint (path,
size and modification time of each; :meth:`~mlnplan.taxonomy.wordnet.WordNetFiles.fingerprint`)
and, per section, its type and byte range. Sections, for ``N`` synsets, ``L`` lemma senses and
``W`` words:

==================  =========  ===============================================================
``pos``             u8 [N]     part of speech, an index into ``"nvasr"``
``lexfile``         u8 [N]     lexicographer file number
``offset``          i32 [N]    byte offset of the synset in its ``data.*`` file
``min_depth``       i16 [N]    shortest hypernym path to a root
``max_depth``       i16 [N]    longest hypernym path to a root
``hyper_ptr/_idx``  i32 CSR    hypernyms, then instance hypernyms (each sorted by name)
``hypo_ptr/_idx``   i32 CSR    hyponyms, then instance hyponyms
``anto_ptr/_idx``   i32 CSR    antonyms (the synsets of the lemmas' antonyms, sorted by name)
``lemma_ptr``       i32 [N+1]  synset ``i``'s lemma senses
``lemma_count``     i32 [L]    tagged-sense count of each lemma sense
``word_ptr_<p>``    i32 [W+1]  per part of speech ``p`` in ``nvasr``: word ``k``'s synsets are
``word_idx_<p>``    i32        ``word_idx_p[word_ptr_p[k]:word_ptr_p[k+1]]`` (``index.*`` order)
strings             UTF-8      ``names`` [N], ``lemma_names`` [L], ``words`` [W] (sorted),
                               ``definitions`` [N], ``lexnames``, and per part of speech
                               ``exc_forms_<p>`` (sorted) / ``exc_bases_<p>`` (the ``*.exc``
                               files); each a blob with an i32 ``<name>_ptr`` of end offsets;
                               ``words`` and ``exc_forms_<p>`` with an i32 ``<name>_hash``
                               (crc32, linear probing, ``position + 1``, 0 empty)
==================  =========  ===============================================================

Synset ids are positions in name order. The index is rebuilt when the format version, the
byte order or the fingerprint differs; the build writes a temporary file in the same folder and
renames it into place (under a lock, when the platform has ``fcntl``), so a concurrent or
interrupted build never leaves a broken index.
"""

from __future__ import annotations

import json
import logging
import mmap
import os
import struct
import sys
import threading
import time
import zlib
from array import array
from bisect import bisect_left
from itertools import accumulate
from pathlib import Path

from mlnplan.errors import WordNetNotFoundError

log = logging.getLogger(__name__)

#: Bump when the layout or the meaning of a section changes: old files are then rebuilt.
FORMAT = 3
MAGIC = b"MLNPWNIX"
POS_LETTERS = "nvasr"
_ALIGN = 8

_LOCK = threading.Lock()
_INDEX: WordNetIndex | None = None


def index_path(cache: Path | None = None) -> Path:
    """Where the index lives: ``<cache>/wordnet/index-v<FORMAT>.bin``."""
    from mlnplan.taxonomy.wordnet import cache_root

    return (Path(cache) if cache is not None else cache_root()) / "wordnet" / f"index-v{FORMAT}.bin"


# -- writing ----------------------------------------------------------------------------------

def _exception_table(text: str) -> tuple[list[str], list[str]]:
    """``*.exc`` lines as sorted forms and their space-separated base forms (a later line for
    the same form wins, as in nltk's dictionary)."""
    table: dict[str, str] = {}
    for line in text.splitlines():
        terms = line.split()
        if terms:
            table[terms[0]] = " ".join(terms[1:])
    forms = sorted(table)
    return forms, [table[f] for f in forms]


def _hash_table(encoded: list[bytes]) -> list[int]:
    """Slots (a power of two, at most half full) holding ``position + 1`` of each string at
    ``crc32(string)``, linear probing; 0 marks an empty slot."""
    size = 8
    while size < 2 * len(encoded):
        size *= 2
    mask = size - 1
    table = [0] * size
    for k, e in enumerate(encoded):
        h = zlib.crc32(e) & mask
        while table[h]:
            h = (h + 1) & mask
        table[h] = k + 1
    return table


def _sections_of(parsed) -> dict[str, tuple[str, bytes]]:
    """Section name -> (kind, bytes); kinds are array typecodes or ``"text"``."""
    out: dict[str, tuple[str, bytes]] = {}

    def ints(values, code="i"):
        return (code, array(code, values).tobytes())

    def strings(name, values, *, hashed=False):
        # A blob of UTF-8 strings and the i32 offsets of their ends ([0, end_0, end_1, ...]);
        # with ``hashed`` also an open-addressing table for finding a string's position.
        encoded = [v.encode("utf-8") for v in values]
        ptr = list(accumulate(map(len, encoded), initial=0))
        out[name] = ("text", b"".join(encoded))
        out[name + "_ptr"] = ints(ptr)
        if hashed:
            out[name + "_hash"] = ints(_hash_table(encoded))

    strings("names", parsed.names)
    strings("lemma_names", parsed.lemma_names)
    strings("words", parsed.words, hashed=True)
    strings("definitions", parsed.definitions)
    strings("lexnames", parsed.lexnames)
    for p, body in parsed.exceptions.items():
        forms, bases = _exception_table(body)
        strings(f"exc_forms_{p}", forms, hashed=True)
        strings(f"exc_bases_{p}", bases)
    out.update({
        "pos": ints(parsed.pos, "B"),
        "lexfile": ints(parsed.lexfile, "B"),
        "offset": ints(parsed.offsets),
        "min_depth": ints(parsed.min_depth, "h"),
        "max_depth": ints(parsed.max_depth, "h"),
        "hyper_ptr": ints(parsed.hyper_ptr),
        "hyper_idx": ints(parsed.hyper_idx),
        "hypo_ptr": ints(parsed.hypo_ptr),
        "hypo_idx": ints(parsed.hypo_idx),
        "anto_ptr": ints(parsed.anto_ptr),
        "anto_idx": ints(parsed.anto_idx),
        "lemma_ptr": ints(parsed.lemma_ptr),
        "lemma_count": ints(parsed.lemma_counts),
    })
    for p in POS_LETTERS:
        out[f"word_ptr_{p}"] = ints(parsed.word_ptr[p])
        out[f"word_idx_{p}"] = ints(parsed.word_idx[p])
    return out


def encode_index(parsed, fingerprint: dict) -> bytes:
    """The bytes of an index file for a :class:`~mlnplan.taxonomy.dbfiles.ParsedWordNet`."""
    sections = _sections_of(parsed)
    layout, start = {}, 0
    for name, (kind, body) in sections.items():
        layout[name] = [kind, start, len(body)]
        start += len(body) + (-len(body)) % _ALIGN
    header = {
        "format": FORMAT, "byteorder": sys.byteorder, "source": fingerprint,
        "synsets": len(parsed.names), "sections": layout,
    }
    head = json.dumps(header, sort_keys=True).encode("utf-8")
    prefix = MAGIC + struct.pack("<Q", len(head)) + head
    prefix += b"\0" * ((-len(prefix)) % _ALIGN)
    parts = [prefix]
    for _, body in sections.values():
        parts.append(body)
        parts.append(b"\0" * ((-len(body)) % _ALIGN))
    return b"".join(parts)


def read_header(path: Path) -> dict | None:
    """The header of an index file, or ``None`` when it is missing or not an index."""
    try:
        with open(path, "rb") as fh:
            if fh.read(len(MAGIC)) != MAGIC:
                return None
            (n,) = struct.unpack("<Q", fh.read(8))
            if n > 1 << 20:
                return None
            return json.loads(fh.read(n).decode("utf-8"))
    except (OSError, ValueError, struct.error):
        return None


def _fresh(header: dict | None, fingerprint: dict) -> bool:
    return (header is not None and header.get("format") == FORMAT
            and header.get("byteorder") == sys.byteorder and header.get("source") == fingerprint)


def build_index(files, *, path: Path | None = None, force: bool = False) -> Path:
    """Build the index of ``files`` at ``path`` (default :func:`index_path`) unless it is fresh.

    Parameters
    ----------
    files : WordNetFiles
        The WordNet database files to index.
    path : Path, optional
        The index file.
    force : bool
        Rebuild even when the existing file is fresh.

    Returns
    -------
    Path
        The index file.

    Raises
    ------
    WordNetNotFoundError
        When the folder cannot be written (the message names ``MLNPLAN_CACHE``) or a database
        file is not in WordNet's format.

    Example
    -------
    >>> from mlnplan.taxonomy.wordnet import find_database
    >>> p = build_index(find_database())      # doctest: +SKIP
    >>> read_header(p)["synsets"]              # doctest: +SKIP
    117659
    """
    from mlnplan.fileio import write_bytes_atomically
    from mlnplan.taxonomy.dbfiles import parse_database
    from mlnplan.taxonomy.wordnet import LEXNAMES

    path = Path(path) if path is not None else index_path()
    fingerprint = files.fingerprint()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with _BuildLock(path):
            # Another process may have finished the same build while we waited for the lock.
            if not force and _fresh(read_header(path), fingerprint):
                return path
            t0 = time.perf_counter()
            parsed = parse_database(files, lexnames=LEXNAMES)
            write_bytes_atomically(path, encode_index(parsed, fingerprint))
            _remove_older_formats(path)
            log.info("built the WordNet index %s from %s in %.1f s", path, files.describe(),
                     time.perf_counter() - t0)
    except OSError as exc:
        raise WordNetNotFoundError(
            f"cannot write the WordNet index {path} ({exc}); set MLNPLAN_CACHE to a writable folder"
        ) from exc
    return path


def _remove_older_formats(path: Path) -> None:
    """Delete the index files of earlier formats beside the default one (best effort)."""
    if path.name != f"index-v{FORMAT}.bin":
        return
    for k in range(1, FORMAT):
        for old in (path.with_name(f"index-v{k}.bin"), path.with_name(f"index-v{k}.bin.lock")):
            try:
                old.unlink()
            except OSError:
                pass


class _BuildLock:
    """An exclusive ``flock`` on ``<index>.lock`` (nothing where ``fcntl`` is missing)."""

    def __init__(self, path: Path):
        self._path = path.with_name(path.name + ".lock")
        self._fh = None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            return self
        self._fh = open(self._path, "a+b")
        fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if self._fh is not None:
            self._fh.close()  # closing releases the lock
        return False


# -- reading ----------------------------------------------------------------------------------

class Strings:
    """A read-only sequence of the strings of a text section, decoded one at a time (and kept).

    Supports ``len``, indexing, slicing and :func:`bisect.bisect_left` (the sorted sections),
    so a look-up decodes a few strings instead of splitting the whole section.
    """

    __slots__ = ("_blob", "_ptr", "_memo", "_n", "_hash")

    def __init__(self, blob: memoryview, ptr: memoryview, table: memoryview | None = None):
        self._blob, self._ptr, self._hash = blob, ptr, table
        self._n = len(ptr) - 1
        self._memo: dict[int, str] = {}

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self._n))]
        got = self._memo.get(i)
        if got is None:
            if i < 0:
                i += self._n
            if not 0 <= i < self._n:
                raise IndexError("string index out of range")
            got = self._memo[i] = str(self._blob[self._ptr[i]:self._ptr[i + 1]], "utf-8")
        return got

    def index_of(self, value: str) -> int:
        """Position of ``value``, or -1: through the section's hash table when it has one
        (a probe or two, nothing decoded), else by bisection (sorted sections)."""
        table = self._hash
        if table is None:
            k = bisect_left(self, value)
            return k if k < self._n and self[k] == value else -1
        b = value.encode("utf-8")
        mask = len(table) - 1
        h = zlib.crc32(b) & mask
        blob, ptr = self._blob, self._ptr
        while True:
            k = table[h] - 1
            if k < 0:
                return -1
            if blob[ptr[k]:ptr[k + 1]] == b:
                return k
            h = (h + 1) & mask


class WordNetIndex:
    """Read-only, memory-mapped access to an index file; synsets are integer ids.

    Parameters
    ----------
    path : Path
        An index file written by :func:`build_index`.

    Notes
    -----
    Integer sections are ``memoryview`` casts of the mapping (indexing gives Python ints, no
    copy); strings are decoded one by one when first asked for (:class:`Strings`).
    :meth:`array` gives numpy views for vectorised work (numpy is imported only then).
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        header = read_header(self.path)
        if header is None or header.get("format") != FORMAT or header.get("byteorder") != sys.byteorder:
            raise WordNetNotFoundError(f"{self.path} is not a WordNet index of format {FORMAT}")
        self.header = header
        with open(self.path, "rb") as fh:
            self._mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        head = len(MAGIC) + 8 + struct.unpack("<Q", self._mm[len(MAGIC):len(MAGIC) + 8])[0]
        self._base = head + (-head) % _ALIGN
        self._view = memoryview(self._mm)
        self._layout = header["sections"]
        self.count: int = header["synsets"]
        self._cache: dict[str, object] = {}
        self._rows: dict[str, int] = {}
        self.pos_codes = self._ints("pos")
        self.hyper_ptr = self._ints("hyper_ptr")
        self.hyper_idx = self._ints("hyper_idx")
        self.hypo_ptr = self._ints("hypo_ptr")
        self.hypo_idx = self._ints("hypo_idx")
        self.anto_ptr = self._ints("anto_ptr")
        self.anto_idx = self._ints("anto_idx")
        self.min_depth = self._ints("min_depth")
        self.max_depth = self._ints("max_depth")
        self.lemma_ptr = self._ints("lemma_ptr")
        #: Synset names by id, and every lemma of the ``index.*`` files, sorted.
        self.names = self.strings("names")
        self.words = self.strings("words")

    # -- raw sections -------------------------------------------------------------------------
    def _bytes(self, name: str) -> memoryview:
        kind, start, n = self._layout[name]
        return self._view[self._base + start:self._base + start + n]

    def _ints(self, name: str) -> memoryview:
        got = self._cache.get(name)
        if got is None:
            kind = self._layout[name][0]
            got = self._bytes(name).cast(kind)
            self._cache[name] = got
        return got

    def strings(self, name: str) -> Strings:
        """A text section as a :class:`Strings` sequence (``"names"``, ``"words"``, ...)."""
        got = self._cache.get(name)
        if got is None:
            table = self._ints(name + "_hash") if name + "_hash" in self._layout else None
            got = self._cache[name] = Strings(self._bytes(name), self._ints(name + "_ptr"), table)
        return got

    def array(self, name: str):
        """A read-only numpy view of an integer section (``"hyper_ptr"``, ``"max_depth"``, ...)."""
        import numpy as np

        kind, start, n = self._layout[name]
        return np.frombuffer(self._mm, dtype=np.dtype(kind), count=n // array(kind).itemsize,
                             offset=self._base + start)

    # -- synsets ------------------------------------------------------------------------------
    def name(self, i: int) -> str:
        return self.names[i]

    def pos(self, i: int) -> str:
        """``n``, ``v``, ``a``, ``s`` (satellite) or ``r``."""
        return POS_LETTERS[self.pos_codes[i]]

    def lexname(self, i: int) -> str:
        return self.strings("lexnames")[self._ints("lexfile")[i]]

    def offset(self, i: int) -> int:
        return self._ints("offset")[i]

    def definition(self, i: int) -> str:
        return self.strings("definitions")[i]

    def lemma_names(self, i: int) -> list[str]:
        return self.strings("lemma_names")[self.lemma_ptr[i]:self.lemma_ptr[i + 1]]

    def lemma_counts(self, i: int) -> list[int]:
        return self._ints("lemma_count")[self.lemma_ptr[i]:self.lemma_ptr[i + 1]].tolist()

    def hypernyms(self, i: int) -> list[int]:
        """Hypernyms then instance hypernyms, each group in name order."""
        return self.hyper_idx[self.hyper_ptr[i]:self.hyper_ptr[i + 1]].tolist()

    def hyponyms(self, i: int) -> list[int]:
        return self.hypo_idx[self.hypo_ptr[i]:self.hypo_ptr[i + 1]].tolist()

    def antonyms(self, i: int) -> list[int]:
        """Synsets of the antonyms of synset ``i``'s lemmas, in name order."""
        return self.anto_idx[self.anto_ptr[i]:self.anto_ptr[i + 1]].tolist()

    # -- words --------------------------------------------------------------------------------
    def word_row(self, word: str) -> int:
        """Position of ``word`` in :attr:`words`, or -1 (remembered per word)."""
        k = self._rows.get(word)
        if k is None:
            k = self._rows[word] = self.words.index_of(word)
        return k

    def word_synsets(self, word: str, pos: str) -> list[int]:
        """The synsets ``index.<pos>`` lists for ``word`` (exact, lower-case lemma), in order."""
        k = self.word_row(word)
        if k < 0:
            return []
        ptr = self._ints(f"word_ptr_{pos}")
        return self._ints(f"word_idx_{pos}")[ptr[k]:ptr[k + 1]].tolist()

    def has_word(self, word: str, pos: str) -> bool:
        """nltk's ``pos in _lemma_pos_offset_map[word]`` (``s`` whenever ``a`` is)."""
        k = self.word_row(word)
        if k < 0:
            return False
        ptr = self._ints(f"word_ptr_{'a' if pos == 's' else pos}")
        return ptr[k + 1] > ptr[k]

    def exception(self, form: str, pos: str) -> list[str] | None:
        """The base forms ``<pos>.exc`` lists for ``form`` (``s`` uses the adjectives'), or ``None``."""
        pos = "a" if pos == "s" else pos
        k = self.strings(f"exc_forms_{pos}").index_of(form)
        return None if k < 0 else self.strings(f"exc_bases_{pos}")[k].split()

    def morphy(self, form: str, pos: str) -> list[str]:
        """Base forms of ``form`` that are lemmas of part of speech ``pos``: nltk's ``_morphy``.

        The exception list when ``form`` is in it, else one round of the suffix rules; the form
        itself is tried first; duplicates dropped, order kept.
        """
        forms = self.exception(form, pos)
        if forms is None:
            forms = [form[: -len(old)] + new for old, new in _SUBSTITUTIONS[pos] if form.endswith(old)]
        out: list[str] = []
        for f in [form] + forms:
            if f not in out and self.has_word(f, pos):
                out.append(f)
        return out

    def synset_id(self, name: str) -> int:
        """The id nltk's ``synset(name)`` resolves ``name`` to, or -1.

        ``lemma.pos.NN`` is looked up as nltk does (lower-cased, the ``NN``-th synset of the
        lemma's ``index.*`` list), so a non-canonical name such as ``domestic_dog.n.01`` gives
        ``dog.n.01``'s id; ``pos`` ``s`` must name a satellite. ``NN`` must be at least 1.
        """
        try:
            lemma, pos, number = name.lower().rsplit(".", 2)
            k = int(number) - 1
        except ValueError:
            return -1
        if pos not in POS_LETTERS or k < 0:
            return -1
        ids = self.word_synsets(lemma, pos)
        return ids[k] if k < len(ids) else -1


# nltk's WordNetCorpusReader.MORPHOLOGICAL_SUBSTITUTIONS (WordNet's morph(3WN) rules).
_SUBSTITUTIONS = {
    "n": [("s", ""), ("ses", "s"), ("ves", "f"), ("xes", "x"), ("zes", "z"), ("ches", "ch"),
          ("shes", "sh"), ("men", "man"), ("ies", "y")],
    "v": [("s", ""), ("ies", "y"), ("es", "e"), ("es", ""), ("ed", "e"), ("ed", ""),
          ("ing", "e"), ("ing", "")],
    "a": [("er", ""), ("est", ""), ("er", "e"), ("est", "e")],
    "r": [],
}
_SUBSTITUTIONS["s"] = _SUBSTITUTIONS["a"]


def open_index(files=None, *, path: Path | None = None) -> WordNetIndex:
    """Open the index of ``files`` (default: :func:`~mlnplan.taxonomy.wordnet.find_database`),
    building or rebuilding it first when it is missing or stale.

    Raises
    ------
    WordNetNotFoundError
        When WordNet is nowhere (the message names the command to install it) or the index
        cannot be written.
    """
    from mlnplan.taxonomy.wordnet import INSTALL_HINT, find_database, nltk_data_roots, source_candidates

    if files is None:
        files = find_database()
        if files is None:
            looked = ", ".join(str(p) for p in [r / "corpora" / "wordnet" for r in nltk_data_roots()[:2]]
                               + source_candidates())
            raise WordNetNotFoundError(f"WordNet 3.0 not found (looked in {looked}); {INSTALL_HINT}")
    path = Path(path) if path is not None else index_path()
    if not _fresh(read_header(path), files.fingerprint()):
        build_index(files, path=path)
    return WordNetIndex(path)


def load_index() -> WordNetIndex:
    """The process-wide :class:`WordNetIndex` (opened once; built on first use).

    Example
    -------
    >>> ix = load_index()                       # doctest: +SKIP
    >>> ix.name(ix.synset_id("domestic_dog.n.01"))  # doctest: +SKIP
    'dog.n.01'
    """
    global _INDEX
    if _INDEX is None:
        with _LOCK:
            if _INDEX is None:
                _INDEX = open_index()
    return _INDEX
