"""Where the bundled `grammars/`, `kb/` and `corpora/` folders are.

In a checkout they sit at the repository root; in an installed wheel hatchling has copied them to
``mlnplan/_data/``. Both are found through :mod:`importlib.resources`, so a non-editable install
works the same as a checkout.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

_FOLDERS = ("grammars", "kb", "corpora")


def data_dir(kind: str) -> Path:
    """The folder ``kind`` (``"grammars"``, ``"kb"`` or ``"corpora"``).

    Example
    -------
    >>> data_dir("grammars").name
    'grammars'
    """
    if kind not in _FOLDERS:
        raise ValueError(f"unknown data folder {kind!r}; known: {', '.join(_FOLDERS)}")
    packaged = Path(str(resources.files("mlnplan"))) / "_data" / kind
    if packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parent.parent / kind
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"mlnplan data folder {kind!r} not found (looked in {packaged} and {checkout})")


def grammar_text(name: str) -> str:
    """Text of ``grammars/<name>``."""
    return (data_dir("grammars") / name).read_text(encoding="utf-8")


def kb_path(name: str) -> Path:
    """Path of ``kb/<name>``."""
    return data_dir("kb") / name


def corpus_path(*parts: str) -> Path:
    """Path under ``corpora/``."""
    return data_dir("corpora").joinpath(*parts)


def cache_root() -> Path:
    """Root of mlnplan's cache: ``$MLNPLAN_CACHE``, ``$XDG_CACHE_HOME/mlnplan`` or
    ``~/.cache/mlnplan`` (also :func:`mlnplan.taxonomy.wordnet.cache_root`).

    Example
    -------
    >>> isinstance(cache_root(), Path)
    True
    """
    env = os.environ.get("MLNPLAN_CACHE")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "mlnplan"


def source_fingerprint(prefix: bytes, packages) -> str:
    """SHA-256 (hex) of ``prefix`` and of the ``.py`` files of mlnplan's ``packages`` (names
    and contents, in order): the key of a cache whose entries those modules' code gives its
    meaning, so an entry made by older code is never reused. Reads the files only (importing
    a package could load what the cache is there to avoid)."""
    import hashlib

    root = Path(__file__).parent
    h = hashlib.sha256(prefix)
    for pkg in packages:
        for f in sorted((root / pkg).glob("*.py")):
            h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()
