"""Finding WordNet 3.0, and opening it with nltk when nltk objects are wanted.

The queries of :mod:`mlnplan.taxonomy` are answered from a compact index
(:mod:`mlnplan.taxonomy.index`) built from the database files :func:`find_database` finds,
without importing nltk; :func:`load_wordnet` (nltk's reader) is for callers that want nltk
objects, and for the tests that compare the two.

Where WordNet comes from, in order:

1. nltk's own data, when ``nltk.data.find("corpora/wordnet")`` already works (what
   ``nltk.download("wordnet")`` installs on a normal machine);
2. a WordNet database folder: ``$WNSEARCHDIR`` (the variable WordNet's own tools read), or
   Debian's ``wordnet-base`` + ``wordnet-sense-index`` in ``/usr/share/wordnet``.

nltk 3.10 only opens files under a root listed on ``nltk.data.path`` (symbolic links that lead
elsewhere are refused), and Debian's copy has no ``lexnames`` file. So for case 2 the database
files are *copied* once into an nltk-style folder ``<cache>/nltk_data/corpora/wordnet`` with a
``lexnames`` written from its fixed, documented contents. The cache root is ``$MLNPLAN_CACHE``,
else ``$XDG_CACHE_HOME/mlnplan``, else ``~/.cache/mlnplan``. The folder is built in a temporary
sibling and renamed into place, so a concurrent or interrupted build never leaves half a corpus;
a ``SOURCE`` file records where it came from and the sizes of the files, and the folder is
rebuilt when they no longer match.

Nothing here runs at import time and nltk is imported only inside functions; the opened reader
is cached for the life of the process (:func:`load_wordnet`).
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import sys
import tempfile
import threading
import warnings
from dataclasses import dataclass
from pathlib import Path

from mlnplan.errors import WordNetNotFoundError

log = logging.getLogger(__name__)

#: The 45 lexicographer files of WordNet 3.0, numbered 00..44 in this order, as listed in the
#: ``lexnames(5WN)`` manual page (WordNet 3.0 "File Formats"; e.g.
#: https://wordnet.princeton.edu/documentation/lexnames5wn). Each synset's line in a
#: ``data.*`` file stores its lexicographer file as this two-digit number.
LEXNAMES: tuple[str, ...] = (
    "adj.all", "adj.pert", "adv.all",
    "noun.Tops", "noun.act", "noun.animal", "noun.artifact", "noun.attribute", "noun.body",
    "noun.cognition", "noun.communication", "noun.event", "noun.feeling", "noun.food",
    "noun.group", "noun.location", "noun.motive", "noun.object", "noun.person",
    "noun.phenomenon", "noun.plant", "noun.possession", "noun.process", "noun.quantity",
    "noun.relation", "noun.shape", "noun.state", "noun.substance", "noun.time",
    "verb.body", "verb.change", "verb.cognition", "verb.communication", "verb.competition",
    "verb.consumption", "verb.contact", "verb.creation", "verb.emotion", "verb.motion",
    "verb.perception", "verb.possession", "verb.social", "verb.stative", "verb.weather",
    "adj.ppl",
)

# Third field of a lexnames line: the syntactic category (lexnames(5WN), "Syntactic Category").
_CATEGORY = {"noun": 1, "verb": 2, "adj": 3, "adv": 4}

#: Files nltk's WordNetCorpusReader opens (all must be present in the source folder).
REQUIRED_FILES: tuple[str, ...] = (
    "index.noun", "index.verb", "index.adj", "index.adv",
    "data.noun", "data.verb", "data.adj", "data.adv",
    "noun.exc", "verb.exc", "adj.exc", "adv.exc",
    "index.sense",
)
#: Files copied when present (nltk uses them for lemma counts; they are optional).
OPTIONAL_FILES: tuple[str, ...] = ("cntlist.rev", "cntlist", "frames.vrb", "sents.vrb", "sentidx.vrb")
#: Files the compact index (:mod:`mlnplan.taxonomy.index`) is built from, when present.
INDEX_FILES: tuple[str, ...] = tuple(f for f in REQUIRED_FILES if f != "index.sense") + (
    "cntlist.rev", "lexnames", "index.sense",
)

DEBIAN_DIR = Path("/usr/share/wordnet")

INSTALL_HINT = (
    "install WordNet 3.0 with: sudo apt-get install wordnet-base wordnet-sense-index "
    "(or, with network access: python -c \"import nltk; nltk.download('wordnet')\")"
)

_LOCK = threading.Lock()
_READER = None


def lexnames_text() -> str:
    """The contents of WordNet's ``lexnames`` file: ``NN<tab>name<tab>category`` lines.

    Example
    -------
    >>> lexnames_text().splitlines()[3]
    '03\\tnoun.Tops\\t1'
    """
    return "".join(
        f"{i:02d}\t{name}\t{_CATEGORY[name.split('.')[0]]}\n" for i, name in enumerate(LEXNAMES)
    )


def cache_root() -> Path:
    """Root of mlnplan's cache (:func:`mlnplan.resources.cache_root`).

    Example
    -------
    >>> isinstance(cache_root(), Path)
    True
    """
    from mlnplan.resources import cache_root as root

    return root()


def nltk_data_dir() -> Path:
    """The nltk data folder mlnplan builds (``<cache>/nltk_data``)."""
    return cache_root() / "nltk_data"


def source_candidates() -> list[Path]:
    """WordNet database folders to try, in order: ``$WNSEARCHDIR``, then Debian's."""
    out = []
    env = os.environ.get("WNSEARCHDIR")
    if env:
        out.append(Path(env).expanduser())
    out.append(DEBIAN_DIR)
    return out


def find_source() -> Path | None:
    """The first candidate folder that holds every file in :data:`REQUIRED_FILES`, or ``None``."""
    for cand in source_candidates():
        if all((cand / f).is_file() for f in REQUIRED_FILES):
            return cand
    return None


def nltk_data_roots() -> list[Path]:
    """The folders nltk searches for its data, in nltk's order (``nltk.data.path`` at start-up).

    ``$NLTK_DATA`` (``os.pathsep``-separated), ``~/nltk_data``, then ``<sys.prefix>/nltk_data``,
    ``<sys.prefix>/share/nltk_data``, ``<sys.prefix>/lib/nltk_data`` and the four system
    folders; found without importing nltk.
    """
    out = [Path(d).expanduser() for d in os.environ.get("NLTK_DATA", "").split(os.pathsep) if d]
    home = os.path.expanduser("~/")
    if home != "~/":
        out.append(Path(home) / "nltk_data")
    prefix = Path(sys.prefix)
    out += [prefix / "nltk_data", prefix / "share" / "nltk_data", prefix / "lib" / "nltk_data"]
    out += [Path(p) for p in ("/usr/share/nltk_data", "/usr/local/share/nltk_data",
                              "/usr/lib/nltk_data", "/usr/local/lib/nltk_data")]
    return out


@dataclass(frozen=True, slots=True)
class WordNetFiles:
    """WordNet's database files: a folder, or a zip archive (nltk's ``wordnet.zip``).

    Parameters
    ----------
    path : Path
        The folder, or the zip file.
    member_prefix : str or None
        Inside a zip, the folder of the files (``"wordnet/"``); ``None`` for a folder.
    origin : str
        Where it was found (``"nltk data"``, ``"$WNSEARCHDIR"``, ``"Debian"``), for messages.
    """

    path: Path
    member_prefix: str | None = None
    origin: str = "folder"

    def describe(self) -> str:
        return str(self.path) if self.member_prefix is None else f"{self.path}/{self.member_prefix.rstrip('/')}"

    def _members(self) -> dict:
        import zipfile

        with zipfile.ZipFile(self.path) as zf:
            return {i.filename[len(self.member_prefix):]: i for i in zf.infolist()
                    if i.filename.startswith(self.member_prefix)}

    def has(self, name: str) -> bool:
        if self.member_prefix is None:
            return (self.path / name).is_file()
        return name in self._members()

    def read_bytes(self, name: str) -> bytes:
        if self.member_prefix is None:
            return (self.path / name).read_bytes()
        import zipfile

        with zipfile.ZipFile(self.path) as zf:
            return zf.read(self.member_prefix + name)

    def fingerprint(self) -> dict:
        """Path, size and modification time of every file the index is built from."""
        files = {}
        if self.member_prefix is None:
            for name in INDEX_FILES:
                try:
                    st = (self.path / name).stat()
                except OSError:
                    continue
                files[name] = [st.st_size, st.st_mtime_ns]
        else:
            st = self.path.stat()
            files[self.path.name] = [st.st_size, st.st_mtime_ns]
        return {"path": str(self.path.resolve()), "member_prefix": self.member_prefix, "files": files}


def _complete(files: WordNetFiles) -> bool:
    try:
        return all(files.has(f) for f in REQUIRED_FILES)
    except (OSError, ValueError):  # an unreadable folder, a damaged zip
        return False


def find_database() -> WordNetFiles | None:
    """WordNet's database files, found without importing nltk, or ``None``.

    The order is :func:`load_wordnet`'s: nltk's data (``corpora/wordnet/`` or
    ``corpora/wordnet.zip`` under a folder of :func:`nltk_data_roots`), then ``$WNSEARCHDIR``,
    then Debian's ``/usr/share/wordnet``.
    """
    for root in nltk_data_roots():
        folder = root / "corpora" / "wordnet"
        if folder.is_dir():
            cand = WordNetFiles(folder, origin="nltk data")
            if _complete(cand):
                return cand
        archive = root / "corpora" / "wordnet.zip"
        if archive.is_file():
            cand = WordNetFiles(archive, member_prefix="wordnet/", origin="nltk data")
            if _complete(cand):
                return cand
    source = find_source()
    if source is None:
        return None
    origin = "Debian" if source == DEBIAN_DIR else "$WNSEARCHDIR"
    return WordNetFiles(source, origin=origin)


def _fingerprint(source: Path) -> dict:
    files = {}
    for name in REQUIRED_FILES + OPTIONAL_FILES:
        p = source / name
        if p.is_file():
            files[name] = p.stat().st_size
    return {"source": str(source.resolve()), "files": files}


def build_corpus(source: Path, *, dest_root: Path | None = None) -> Path:
    """Build (or reuse) an nltk-style ``corpora/wordnet`` folder from a WordNet database folder.

    Parameters
    ----------
    source : Path
        A folder with WordNet's ``index.*``, ``data.*``, ``*.exc`` and ``index.sense`` files.
    dest_root : Path, optional
        The nltk data folder to build in (default :func:`nltk_data_dir`).

    Returns
    -------
    Path
        ``<dest_root>/corpora/wordnet``. An existing folder whose ``SOURCE`` record matches
        ``source`` is reused untouched.

    Example
    -------
    >>> import tempfile
    >>> src = find_source()
    >>> if src is not None:
    ...     with tempfile.TemporaryDirectory() as d:
    ...         out = build_corpus(src, dest_root=Path(d))
    ...         assert (out / "lexnames").read_text() == lexnames_text()
    """
    source = Path(source)
    missing = [f for f in REQUIRED_FILES if not (source / f).is_file()]
    if missing:
        raise WordNetNotFoundError(
            f"{source} is not a WordNet database folder (missing {', '.join(missing)}); {INSTALL_HINT}"
        )
    dest_root = Path(dest_root) if dest_root is not None else nltk_data_dir()
    target = dest_root / "corpora" / "wordnet"
    stamp = target / "SOURCE"
    want = _fingerprint(source)
    if stamp.is_file():
        try:
            if json.loads(stamp.read_text(encoding="utf-8")) == want:
                return target
        except (OSError, ValueError):
            pass
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".wordnet-", dir=target.parent))
    try:
        for name in want["files"]:
            # Copy, not symlink: nltk 3.10 refuses links that resolve outside nltk.data.path.
            shutil.copyfile(source / name, tmp / name)
        (tmp / "lexnames").write_text(lexnames_text(), encoding="utf-8")
        os.chmod(tmp, 0o755)  # mkdtemp makes it private; the corpus is not secret
        (tmp / "SOURCE").write_text(json.dumps(want, indent=1, sort_keys=True), encoding="utf-8")
        if target.exists():
            # A stale build: move it aside first, so the rename below is atomic.
            old = Path(tempfile.mkdtemp(prefix=".wordnet-old-", dir=target.parent))
            os.replace(target, old / "wordnet")
            shutil.rmtree(old, ignore_errors=True)
        try:
            os.replace(tmp, target)
        except OSError:
            # Another process finished the same build first; use theirs.
            if not stamp.is_file():
                raise
            shutil.rmtree(tmp, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    log.info("built nltk WordNet corpus in %s from %s", target, source)
    return target


def _nltk_own_wordnet():
    """nltk's already-installed WordNet reader, or ``None`` when nltk has no WordNet data."""
    import nltk

    try:
        nltk.data.find("corpora/wordnet")
    except LookupError:
        try:
            nltk.data.find("corpora/wordnet.zip")
        except LookupError:
            return None
    from nltk.corpus import wordnet

    wordnet.ensure_loaded()
    return wordnet


def open_corpus(path: Path):
    """Open an nltk-style WordNet folder with nltk's ``WordNetCorpusReader``.

    The folder's nltk data root (two levels up) is appended to ``nltk.data.path`` when missing,
    because nltk only opens files below a listed root.
    """
    import nltk
    from nltk.corpus.reader.wordnet import WordNetCorpusReader

    path = Path(path).resolve()
    data_root = str(path.parent.parent)
    if data_root not in [str(p) for p in nltk.data.path]:
        nltk.data.path.append(data_root)
    with warnings.catch_warnings():
        # "The multilingual functions are not available": we open English WordNet only.
        warnings.simplefilter("ignore", UserWarning)
        return WordNetCorpusReader(str(path), None)


def load_wordnet():
    """The WordNet 3.0 reader of this process (nltk's ``WordNetCorpusReader``), opened once.

    Raises
    ------
    WordNetNotFoundError
        When neither nltk's data nor a WordNet database folder is installed; the message names
        the command to run.

    Example
    -------
    >>> wn = load_wordnet()  # doctest: +SKIP
    >>> wn.synset("apple.n.01").lexname()  # doctest: +SKIP
    'noun.food'
    """
    global _READER
    if _READER is not None:
        return _READER
    with _LOCK:
        if _READER is None:
            reader = _nltk_own_wordnet()
            if reader is None:
                source = find_source()
                if source is None:
                    looked = ", ".join(str(p) for p in source_candidates())
                    raise WordNetNotFoundError(
                        f"WordNet 3.0 not found (nltk data: none; looked in {looked}); {INSTALL_HINT}"
                    )
                try:
                    folder = build_corpus(source)
                except OSError as exc:
                    raise WordNetNotFoundError(
                        f"cannot build the WordNet cache in {nltk_data_dir()} ({exc}); "
                        "set MLNPLAN_CACHE to a writable folder"
                    ) from exc
                reader = open_corpus(folder)
            _READER = reader
    return _READER


def wordnet_available() -> bool:
    """True when WordNet can be opened: its compact index is opened (built on first use) and
    kept; nltk is not loaded."""
    from mlnplan.taxonomy.index import load_index

    try:
        load_index()
    except WordNetNotFoundError:
        return False
    return True
