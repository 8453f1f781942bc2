"""``#include "file"``: reading a `.mln` file together with the files it includes.

A path is relative to the including file (for text given as a string, to the current
directory). Environment variables in it are expanded (``$PRAC_HOME/pracmodules/...``, as PRAC's
files write; ``${NAME}`` too), and one that is not set is an error. Unless the caller passes
``allow_include_escape=True`` (``--allow-include-escape`` on the command line), an absolute path
or a path that leads out of the top-level file's folder (``../x.mln``) is refused. A missing file, an
unreadable one and an include cycle raise :class:`~mlnplan.errors.IncludeError` naming the file
and the ``#include`` line. pracmln's ``#include <file>`` (a file of the same project) is read as
a path relative to the including file too.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from mlnplan.errors import IncludeError, MLNError
from mlnplan.syntax.diagnostics import Location, located
from mlnplan.syntax.source import Entry, layout_entries, read_statements, read_text_file


def _is_within(path: Path, folder: Path) -> bool:
    try:
        path.relative_to(folder)
    except ValueError:
        return False
    return True


ESCAPE_HINT = "pass allow_include_escape=True, or --allow-include-escape on the command line, to permit"
"""How to allow an include out of the model's folder (the library call and the CLI flag)."""

_ENV = re.compile(r"\$(?:\{(\w+)\}|(\w+))")


def _expand(raw: str, loc: Location) -> str:
    """``raw`` with ``$NAME`` / ``${NAME}`` replaced from the environment."""
    def value(match: re.Match) -> str:
        name = match.group(1) or match.group(2)
        if name not in os.environ:
            raise IncludeError(located(
                f"#include {raw!r}: the environment variable {name} is not set (set it to the "
                f"folder the path starts from, e.g. export {name}=/path/to/it)", loc))
        return os.environ[name]

    return _ENV.sub(value, raw)


def _resolve(stmt, *, base: Path, root: Path, allow_escape: bool) -> Path:
    loc = Location(stmt.loc.file, stmt.loc.line, stmt.extra.get("column", stmt.loc.column), stmt.loc.text)
    raw = stmt.name
    if not raw.strip():
        raise IncludeError(located("#include of an empty file name", loc))
    if "\x00" in raw:
        raise IncludeError(located(f"#include {raw!r}: a file name cannot contain a NUL character", loc))
    expanded = _expand(raw, loc) if "$" in raw else raw
    target = Path(expanded)
    if target.is_absolute() and not allow_escape:
        shown = repr(raw) if expanded == raw else f"{raw!r} (= {expanded!r})"
        raise IncludeError(located(
            f"#include {shown}: absolute paths are not allowed ({ESCAPE_HINT})", loc))
    try:
        resolved = (base / target).resolve()
    except (OSError, RuntimeError, ValueError) as exc:
        raise IncludeError(located(f"#include {raw!r}: cannot resolve the path: {exc}", loc)) from None
    if not allow_escape and not _is_within(resolved, root):
        raise IncludeError(located(
            f"#include {raw!r} leads out of the folder {str(root)!r} ({ESCAPE_HINT})", loc))
    try:
        is_file = resolved.is_file()
    except (OSError, ValueError):
        is_file = False
    if not is_file:
        raise IncludeError(located(f"#include {raw!r}: file {str(resolved)!r} not found", loc))
    return resolved


def disk_opener(root: Path, *, allow_escape: bool, record=None):
    """The opener of includes from files: ``opener(stmt, base) -> (key, file name, text,
    base of the included file's own includes)``, relative to ``base``, confined to ``root``.
    ``record(path, text)``, if given, hears of every file read (the parse cache checks them
    before it reuses a parse)."""
    def open_include(stmt, base):
        target = _resolve(stmt, base=base, root=root, allow_escape=allow_escape)
        try:
            included = read_text_file(target)
        except MLNError as exc:
            raise IncludeError(located(f"#include {stmt.name!r}: {exc}", stmt.loc)) from None
        if record is not None:
            record(target, included)
        return target, str(target), included, target.parent

    return open_include


def load_entries(text: str, *, file: str, path: Path | None, allow_escape: bool,
                 opener=None, record=None) -> list[Entry]:
    """The layout entries of ``text`` with every ``#include`` replaced by an ``"include"``
    entry followed by the included file's entries (recursively). ``opener`` reads an include
    (default: :func:`disk_opener`, with ``record``; a pracmln project reads its own members)."""
    root = (path.parent if path is not None else Path.cwd()).resolve()
    stack = [path.resolve()] if path is not None else []
    if opener is None:
        opener = disk_opener(root, allow_escape=allow_escape, record=record)
    return _load(text, file=file, base=root, stack=stack, opener=opener)


def _load(text, *, file, base, stack, opener):
    statements, comments = read_statements(text, file)
    out: list[Entry] = []
    for entry in layout_entries(text, statements, comments):
        if entry.kind != "stmt" or entry.stmt.kind != "include":
            out.append(entry)
            continue
        stmt = entry.stmt
        key, name, included, inner_base = opener(stmt, base)
        if key in stack:
            chain = " -> ".join(Path(str(k)).name for k in stack[stack.index(key):] + [key])
            raise IncludeError(located(f"#include cycle: {chain}", stmt.loc))
        inner = _load(included, file=name, base=inner_base, stack=stack + [key], opener=opener)
        out.append(Entry("include", stmt=stmt, text=stmt.name, count=len(inner)))
        out.extend(inner)
    return out
