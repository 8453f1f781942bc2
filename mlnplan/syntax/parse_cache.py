"""Parsed ``.mln`` files kept on disk, so a large model is parsed once, not at every run.

pracmln's ``meals`` example (2.4 MB, 19,649 lines of conditional probability tables) took
11.5 s to parse, most of it Lark's LALR parse of 824,000 tokens, and 1.5 s to read back:
``mlnplan query`` on it again, with other evidence or queries, reads the parse back instead. An entry is a pickle of
the :class:`~mlnplan.logic.MLN` in ``<cache root>/mln/`` (:func:`mlnplan.resources.cache_root`),
named by a SHA-256 of the file's text and path, the parse options and the code that gives a
parsed model its meaning (the ``logic`` and ``syntax`` packages, so an entry made by older code
is never reused). It also lists every file ``#include`` read and a hash of its text: when one
of them changed, or is gone, the file is parsed again, and its new parse replaces the old
entry (an edited model does not pile up entries). Only parses that took at least
:data:`MIN_SECONDS` are kept (a small model parses in milliseconds; its entry would only take
room). An unreadable or unwritable cache, or ``MLNPLAN_NO_PARSE_CACHE=1``, falls back to parsing.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

__all__ = ["MIN_SECONDS", "parse_file", "through_cache"]

#: Parses shorter than this (seconds) are not written to the cache.
MIN_SECONDS = 0.5
_VERSION = b"mln-parse-cache-v1\0"


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()


def _cache_file(path: Path, text: str, options: tuple, contents: str) -> Path | None:
    from mlnplan.resources import cache_root, source_fingerprint

    where = repr((str(path.resolve()), options))
    key = source_fingerprint(_VERSION + where.encode() + b"\0" + text.encode("utf-8", "surrogatepass")
                             + b"\0" + contents.encode("utf-8", "surrogatepass"), ("logic", "syntax"))
    try:
        # named by the file and options first, so a new parse of an edited file replaces the old one
        return cache_root() / "mln" / f"{_sha(where)[:16]}-{key[:32]}.pickle"
    except OSError:
        return None


def _fresh(deps) -> bool:
    from mlnplan.errors import MLNError
    from mlnplan.syntax.source import read_text_file

    for name, digest in deps:
        try:
            if _sha(read_text_file(Path(name))) != digest:
                return False
        except (MLNError, OSError):
            return False
    return True


def parse_file(path: Path, text: str | None = None, *, file: str | None = None, grammar: str = "auto",
               allow_include_escape: bool = False, min_seconds: float | None = None):
    """The :class:`~mlnplan.logic.MLN` of the ``.mln`` file ``path`` (its ``text``, if already
    read), through the cache (module docstring); ``min_seconds``: the shortest parse kept."""
    from mlnplan.syntax.include import load_entries
    from mlnplan.syntax.mln_parser import build_mln
    from mlnplan.syntax.source import read_text_file

    path = Path(path)
    text = read_text_file(path) if text is None else text

    def parse(record):
        entries = load_entries(text, file=file or str(path), path=path, allow_escape=allow_include_escape,
                               record=record)
        return build_mln(entries, grammar=grammar, source=str(path))

    return through_cache(path, text, (grammar, bool(allow_include_escape)), parse, min_seconds)


def through_cache(path: Path, text: str, options: tuple, parse, min_seconds: float | None = None, *,
                  contents: str = ""):
    """``parse(record)`` through the cache, keyed by ``path``, ``text``, ``options`` and
    ``contents`` (whatever else the parse reads that is not a file on disk: a project's other
    models). ``parse`` gets a function ``record(file, text)`` to call for every file on disk
    that ``#include`` reads, and returns the MLN."""
    import pickle

    if os.environ.get("MLNPLAN_NO_PARSE_CACHE"):
        return parse(None)
    cache = _cache_file(path, text, options, contents)
    if cache is not None:
        try:
            with open(cache, "rb") as fh:
                entry = pickle.load(fh)
            if _fresh(entry["deps"]):
                return entry["mln"]
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError, KeyError,
                TypeError, ValueError):
            pass
    deps: list[tuple[str, str]] = []
    t0 = time.perf_counter()
    mln = parse(lambda name, included: deps.append((str(name), _sha(included))))
    if cache is not None and time.perf_counter() - t0 >= (MIN_SECONDS if min_seconds is None else min_seconds):
        from mlnplan.fileio import write_bytes_atomically

        try:
            cache.parent.mkdir(parents=True, exist_ok=True)
            write_bytes_atomically(cache, pickle.dumps({"mln": mln, "deps": deps},
                                                       protocol=pickle.HIGHEST_PROTOCOL))
            stem = cache.name.split("-", 1)[0]
            for old in cache.parent.glob(f"{stem}-*.pickle"):  # earlier versions of this file
                if old != cache:
                    old.unlink(missing_ok=True)
        except (OSError, pickle.PicklingError, TypeError, AttributeError):
            pass
    return mln
