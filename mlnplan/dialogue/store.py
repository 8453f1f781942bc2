"""The user's knowledge file: what the dialogue learned, as instruction sheets.

The file is in the sheet format of ``corpora/howtos`` (:mod:`mlnplan.plans.sheets`), so a
person can read and edit it; by default it is ``$XDG_DATA_HOME/mlnplan/learned.sheets``
(``~/.local/share/mlnplan/learned.sheets``), and ``mlnplan repl --kb PATH`` names another.
Every save replaces the whole file atomically (:func:`mlnplan.plans.write_sheets`: temporary
file, flush, fsync, rename), so a crash or a kill mid-write leaves the previous file whole.
Sheets another process added to the file since this one read it are kept. Comments between
sheets are not kept when the dialogue rewrites the file (the header comment is).

Example
-------
>>> import tempfile, pathlib
>>> store = KnowledgeStore(pathlib.Path(tempfile.mkdtemp()) / "learned.sheets")
>>> store.load()
()
"""

from __future__ import annotations

import os
from pathlib import Path

FILE_NAME = "learned.sheets"
HEADER = ("# What mlnplan's dialogue (mlnplan repl) learned: instruction sheets in the format of\n"
          "# corpora/howtos (see docs/plans.md). Edit freely; the dialogue rewrites this file\n"
          "# atomically and keeps its sheets (comments between sheets are not kept).")


def default_store_path() -> Path:
    """``$XDG_DATA_HOME/mlnplan/learned.sheets``, or ``~/.local/share/mlnplan/learned.sheets``."""
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local",
                                                           "share")
    return Path(base) / "mlnplan" / FILE_NAME


class KnowledgeStore:
    """Reads and writes one knowledge file (see the module docstring)."""

    def __init__(self, path=None):
        self.path = Path(path) if path is not None else default_store_path()
        self._mine: tuple = ()   # what this process's dialogue knows of the file
        self._header = HEADER

    def _read(self):
        from mlnplan.plans.actioncores import load_actioncores, roles_of
        from mlnplan.plans.sheets import parse_sheet_file

        if not self.path.exists():
            return (), HEADER
        text = self.path.read_text(encoding="utf-8")
        f = parse_sheet_file(text, file=str(self.path), roles_of=roles_of(load_actioncores()))
        return f.sheets, f.header or HEADER

    def load(self) -> tuple:
        """The sheets in the file (``()`` when it does not exist yet).

        Raises
        ------
        SheetFormatError
            When the file does not read (file, line, column): it is then never overwritten.
        """
        self._mine, self._header = self._read()
        return self._mine

    def save(self, sheets) -> tuple:
        """Make the file hold ``sheets`` (plus any sheet another process added meanwhile);
        atomic. Returns what the file now holds."""
        from mlnplan.plans.sheets import write_sheets

        current, header = self._read()
        foreign = tuple(s for s in current if s not in self._mine and s not in sheets)
        out = tuple(sheets) + foreign
        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_sheets(self.path, out, header=header or self._header)
        self._mine = tuple(sheets)
        return out
