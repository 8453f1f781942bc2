"""pracmln projects: ``.pracmln`` zip archives holding ``mlns/``, ``dbs/``, ``emlns/``,
``learn.conf`` and ``query.conf``.

:func:`read_project` reads an archive into memory (nothing is extracted to disk) with bounds:
the archive file, its uncompressed members together (both by the input limit of
:func:`mlnplan.fileio.input_limit`, 64 MiB unless ``--max-input-bytes`` says otherwise; pracmln's
largest example model is 2.4 MB) and the number of members are capped, a member whose name
is absolute or climbs out (``../x``) is refused, and a member is read only up to its cap
whatever its header claims. The ``.conf`` files are Python-dict-like text (pracmln writes JSON
and reads them with ``eval``); here they are read with :func:`json.loads` or
:func:`ast.literal_eval`, which never run code.

:meth:`Project.query_settings` maps ``query.conf`` to mlnplan's options: the model and the
evidence (member names), the queries, the logic (``FirstOrderLogic`` → ``"fol"``,
``FuzzyLogic`` → ``"fuzzy"``), the grammar (``StandardGrammar`` → ``"alchemy"``,
``PRACGrammar`` → ``"prac"``, pracmln's default when the key is missing), the world
(``cw: 1`` closes every non-query predicate; ``cw: 0`` is pracmln's open world), the closed
predicates ``cw_preds``, the inference method where mlnplan has one (:data:`METHODS`), and
``ignore_unknown_preds``. ``params`` (pracmln's method parameters) are not used.

:func:`load_project_mln` / :func:`load_project_db` parse members; messages name them
``smokers.pracmln:mlns/smoking.mln:3:5``. An ``#include "x.mln"`` (or pracmln's
``#include <x.mln>``) reads the project's member ``mlns/x.mln``.

Example
-------
>>> import json, os, tempfile, zipfile
>>> path = os.path.join(tempfile.mkdtemp(), "smokers.pracmln")
>>> with zipfile.ZipFile(path, "w") as z:
...     z.writestr("mlns/smoking.mln", "Smokes(person)\\n1 Smokes(x)\\n")
...     z.writestr("query.conf", json.dumps({"mln": "smoking.mln", "queries": "Smokes",
...                                          "method": "EnumerationAsk", "cw": 0,
...                                          "grammar": "StandardGrammar"}))
>>> s = read_project(path).query_settings()
>>> s.mln, s.queries, s.method, s.grammar, s.closed_world
('smoking.mln', ('Smokes',), 'exact', 'alchemy', False)
"""

from __future__ import annotations

import ast
import json
import posixpath
import zipfile
from dataclasses import dataclass
from pathlib import Path

from mlnplan.errors import IncludeError, MLNError
from mlnplan.logic.mln import MLN
from mlnplan.syntax.diagnostics import Location, located
from mlnplan.fileio import input_limit, limit_message
from mlnplan.syntax.source import decode_text, prepare_text

MAX_MEMBERS = 10_000
"""Archives with more members are refused."""

MAX_CONF_BYTES = 2 ** 20
"""Largest ``learn.conf`` / ``query.conf``."""

FOLDERS = ("mlns", "dbs", "emlns")

METHODS = {"EnumerationAsk": "exact", "MCSAT": "mcsat", "MC-SAT": "mcsat",
           "WCSPInference": "exact-map", "SAMaxWalkSAT": "map", "MaxWalkSAT": "map",
           "GibbsSampler": "gibbs"}
"""pracmln's inference methods and the mlnplan method each maps to."""

GRAMMARS = {"StandardGrammar": "alchemy", "PRACGrammar": "prac"}
LOGICS = {"FirstOrderLogic": "fol", "FuzzyLogic": "fuzzy"}


@dataclass(frozen=True)
class QuerySettings:
    """What a project's ``query.conf`` asks for, in mlnplan's terms (``None``: not set).

    ``pracmln_method`` is the method as the file names it; ``method`` the mlnplan method it
    maps to (``None`` when mlnplan has none). ``notes`` say what was not carried over.
    """

    mln: str | None = None
    db: str | None = None
    queries: tuple[str, ...] = ()
    logic: str = "fol"
    grammar: str = "prac"
    closed_world: bool = False
    closed: tuple[str, ...] = ()
    method: str | None = None
    pracmln_method: str | None = None
    ignore_unknown_predicates: bool = False
    emln: str | None = None
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Project:
    """The members of a ``.pracmln`` archive: ``(name, text)`` pairs per folder and the two
    configurations (``{}`` when the archive has none)."""

    path: str
    mlns: tuple[tuple[str, str], ...] = ()
    dbs: tuple[tuple[str, str], ...] = ()
    emlns: tuple[tuple[str, str], ...] = ()
    learn_conf: tuple[tuple[str, object], ...] = ()
    query_conf: tuple[tuple[str, object], ...] = ()
    ignored: tuple[str, ...] = ()

    def member(self, folder: str, name: str) -> str:
        """The text of ``folder/name`` (``folder`` one of :data:`FOLDERS`); an error lists the
        members of that folder."""
        for n, text in getattr(self, folder):
            if n == name:
                return text
        names = ", ".join(n for n, _ in getattr(self, folder)) or "none"
        raise MLNError(f"{self.path}: the project has no {folder}/{name} ({folder}/: {names})")

    def names(self, folder: str) -> tuple[str, ...]:
        return tuple(n for n, _ in getattr(self, folder))

    def query_settings(self) -> QuerySettings:
        """``query.conf`` as :class:`QuerySettings` (see the module docstring).

        Raises
        ------
        MLNError
            For a grammar or logic pracmln does not have, or a model the project lacks.
        """
        conf = dict(self.query_conf)
        where = f"{self.path}:query.conf"
        notes = []
        grammar = _mapped(conf, "grammar", GRAMMARS, "PRACGrammar", where)
        logic = _mapped(conf, "logic", LOGICS, "FirstOrderLogic", where)
        mln = _text(conf.get("mln")) or None
        if mln is None and len(self.mlns) == 1:
            mln = self.mlns[0][0]
        if mln is not None:
            self.member("mlns", mln)
        elif self.mlns:
            raise MLNError(f"{where}: names no model, and the project has several "
                           f"({', '.join(self.names('mlns'))})")
        db = _text(conf.get("db")) or None
        if db is not None and db not in self.names("dbs"):
            notes.append(f"query.conf names the evidence {db}, which the project lacks; no evidence")
            db = None
        pracmln_method = _text(conf.get("method")) or None
        method = METHODS.get(pracmln_method) if pracmln_method else None
        if pracmln_method and method is None:
            notes.append(f"query.conf asks for pracmln's {pracmln_method}, which mlnplan does not have")
        params = _text(conf.get("params"))
        if params.strip():
            notes.append(f"query.conf's method parameters ({params}) are pracmln's and not used")
        emln = None
        if conf.get("use_emln") and _text(conf.get("emln")):
            emln = _text(conf.get("emln"))
            if emln not in self.names("emlns") and emln not in self.names("mlns"):
                raise MLNError(f"{where}: the model extension {emln} is not in the project")
        from mlnplan.syntax.formula_text import split_queries

        return QuerySettings(
            mln=mln, db=db, queries=tuple(split_queries(_text(conf.get("queries")))),
            logic=logic, grammar=grammar, closed_world=bool(conf.get("cw")),
            closed=tuple(n.strip() for n in _text(conf.get("cw_preds")).split(",") if n.strip()),
            method=method, pracmln_method=pracmln_method,
            ignore_unknown_predicates=bool(conf.get("ignore_unknown_preds")), emln=emln,
            notes=tuple(notes))


def _text(value) -> str:
    return value if isinstance(value, str) else ""


def _mapped(conf: dict, key: str, table: dict, default: str, where: str) -> str:
    value = conf.get(key, default) or default
    if value not in table:
        raise MLNError(f"{where}: {key} {value!r} is not one of pracmln's ({', '.join(table)})")
    return table[value]


def is_project(path) -> bool:
    """Whether ``path`` names a pracmln project (by its ``.pracmln`` suffix)."""
    return str(path).endswith(".pracmln")


def _member_name(name: str, where: str) -> str:
    """``name`` checked: relative, no ``..``, no back slashes or NUL (it is never written to
    disk, but a name that would escape a folder is a sign of a crafted archive)."""
    if "\0" in name or "\\" in name or name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        raise MLNError(f"{where}: member {name!r} has an unsafe name (absolute, or with '\\\\' or NUL)")
    parts = name.split("/")
    if ".." in parts:
        raise MLNError(f"{where}: member {name!r} leads out of the archive ('..')")
    return posixpath.normpath(name)


def _read_member(z: zipfile.ZipFile, info: zipfile.ZipInfo, limit: int, where: str) -> str:
    if info.file_size > limit:
        raise MLNError(f"{where}: member {info.filename} is {info.file_size} bytes uncompressed, "
                       f"more than the limit of {limit}")
    try:
        with z.open(info) as f:
            data = f.read(limit + 1)
    except (RuntimeError, NotImplementedError, zipfile.BadZipFile, OSError, EOFError) as exc:
        raise MLNError(f"{where}: cannot read member {info.filename}: {exc}") from None
    if len(data) > limit:  # the header lied about the size
        raise MLNError(f"{where}: member {info.filename} is larger than the limit of {limit} bytes")
    return prepare_text(decode_text(data, f"{where}:{info.filename}"), f"{where}:{info.filename}")


def _read_conf(text: str, where: str) -> tuple[tuple[str, object], ...]:
    """A ``.conf`` file: JSON, or a Python dict literal; never evaluated."""
    try:
        value = json.loads(text)
    except ValueError:
        try:
            value = ast.literal_eval(text.strip())
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError) as exc:
            raise MLNError(f"{where}: not a settings dictionary ({type(exc).__name__}: {exc})") from None
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise MLNError(f"{where}: not a settings dictionary with text keys")
    return tuple(value.items())


def read_project(path, *, max_bytes: int | None = None) -> Project:
    """Read the pracmln project at ``path`` (a ``.pracmln`` zip archive) into memory.

    ``max_bytes`` bounds the archive file and the sum of its uncompressed members (default:
    :func:`mlnplan.fileio.input_limit`).

    Raises
    ------
    MLNError
        For a missing or unreadable file, a file that is not a zip archive, too large an
        archive or member, too many members, an unsafe or repeated member name, a member that
        is not UTF-8 text, or a ``.conf`` that is not a settings dictionary.
    """
    path = Path(path)
    where = str(path)
    limit = input_limit() if max_bytes is None else max_bytes
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise MLNError(f"{where}: file not found") from None
    except OSError as exc:
        raise MLNError(f"{where}: cannot read: {exc.strerror or exc}") from None
    if not path.is_file():
        raise MLNError(f"{where}: not a file")
    if size > limit:
        raise MLNError(limit_message(where, limit))
    try:
        z = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise MLNError(f"{where}: not a pracmln project (a .pracmln file is a zip archive): {exc}") from None
    with z:
        infos = z.infolist()
        if len(infos) > MAX_MEMBERS:
            raise MLNError(f"{where}: {len(infos)} members, more than the limit of {MAX_MEMBERS}")
        total = sum(i.file_size for i in infos)
        if total > limit:
            raise MLNError(limit_message(f"{where} ({total} bytes uncompressed)", limit))
        folders: dict[str, dict[str, str]] = {f: {} for f in FOLDERS}
        confs: dict[str, tuple] = {}
        ignored = []
        seen = set()
        for info in infos:
            if info.is_dir():
                continue
            name = _member_name(info.filename, where)
            if name in seen:
                raise MLNError(f"{where}: member {name} appears twice")
            seen.add(name)
            folder, _, rest = name.partition("/")
            if name in ("learn.conf", "query.conf"):
                confs[name] = _read_conf(_read_member(z, info, MAX_CONF_BYTES, where), f"{where}:{name}")
            elif folder in FOLDERS and rest and "/" not in rest:
                folders[folder][rest] = _read_member(z, info, limit, where)
            else:
                ignored.append(name)
    return Project(path=where, mlns=tuple(folders["mlns"].items()), dbs=tuple(folders["dbs"].items()),
                   emlns=tuple(folders["emlns"].items()), learn_conf=confs.get("learn.conf", ()),
                   query_conf=confs.get("query.conf", ()), ignored=tuple(ignored))


def _project_opener(project: Project, *, allow_escape: bool, record=None):
    """Includes of a project's model: ``#include "x.mln"`` / ``<x.mln>`` read the member
    ``mlns/x.mln``; with ``allow_escape``, a path that is no member is read from disk
    (relative to the archive's folder)."""
    from mlnplan.syntax.include import disk_opener

    disk = disk_opener(Path(project.path).resolve().parent, allow_escape=allow_escape, record=record)
    members = dict(project.mlns) | {f"mlns/{n}": t for n, t in project.mlns}
    members |= {f"emlns/{n}": t for n, t in project.emlns}

    def open_include(stmt, base):
        name = posixpath.normpath(stmt.name.strip())
        if name in members:
            key = name if name.startswith(("mlns/", "emlns/")) else f"mlns/{name}"
            return key, f"{project.path}:{key}", members[name], base
        if allow_escape:
            return disk(stmt, base)
        loc = Location(stmt.loc.file, stmt.loc.line, stmt.extra.get("column", stmt.loc.column), stmt.loc.text)
        raise IncludeError(located(
            f"#include {stmt.name!r}: the project has no mlns/{name} (mlns/: "
            f"{', '.join(project.names('mlns')) or 'none'}); a file outside the project needs "
            "allow_include_escape=True (--allow-include-escape)", loc))

    return open_include


def load_project_mln(project: Project, name: str | None = None, *, grammar: str | None = None,
                     allow_include_escape: bool = False, extension: str | None = None) -> MLN:
    """The model ``mlns/<name>`` of ``project`` (default: the one ``query.conf`` names), read
    with ``grammar`` (default: the project's); ``extension`` names a model extension
    (``emlns/`` or ``mlns/``) read after it, as pracmln's ``use_emln`` does."""
    from mlnplan.syntax.include import load_entries
    from mlnplan.syntax.mln_parser import build_mln

    settings = project.query_settings()
    name = name or settings.mln
    if name is None:
        raise MLNError(f"{project.path}: the project holds no model (mlns/ is empty)")
    text = project.member("mlns", name)
    file = f"{project.path}:mlns/{name}"
    grammar = grammar or settings.grammar

    def parse(record):
        opener = _project_opener(project, allow_escape=allow_include_escape, record=record)
        entries = load_entries(text, file=file, path=None, allow_escape=allow_include_escape, opener=opener)
        if extension:
            folder = "emlns" if extension in project.names("emlns") else "mlns"
            entries += load_entries(project.member(folder, extension), file=f"{project.path}:{folder}/{extension}",
                                    path=None, allow_escape=allow_include_escape, opener=opener)
        return build_mln(entries, grammar=grammar, source=file)

    # kept parsed on disk when slow (mlnplan.syntax.parse_cache); the key holds every model of
    # the archive, which its includes and extension may read
    from mlnplan.syntax.parse_cache import through_cache

    members = repr(tuple(sorted(project.mlns)) + tuple(sorted(project.emlns)))
    return through_cache(Path(file), text, (grammar, bool(allow_include_escape), extension), parse,
                         contents=members)


def load_project_db(project: Project, name: str, mln: MLN, *, ignore_unknown_predicates: bool = False):
    """The databases of the project's member ``dbs/<name>`` (see :func:`~mlnplan.syntax.parse_db`)."""
    from mlnplan.syntax.db_parser import read_databases

    file = f"{project.path}:dbs/{name}"
    return read_databases(project.member("dbs", name), mln, file=file, source=file,
                          ignore_unknown_predicates=ignore_unknown_predicates)


__all__ = ["Project", "QuerySettings", "read_project", "is_project", "load_project_mln",
           "load_project_db", "METHODS", "MAX_MEMBERS"]
