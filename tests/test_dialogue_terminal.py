"""The terminal path of `mlnplan repl`, for real: a pseudo-terminal, keys typed into it
(prompt_toolkit reads them), the screen read back. Completion with Tab, Ctrl-C cancels
without leaving, Ctrl-D leaves, and what was learned is in the knowledge file after."""

import os
import pty
import re
import select
import subprocess
import sys
import time

import pytest

from conftest import ROOT

_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b[()][A-Z0-9]|\x1b[=>]|\r")


@pytest.fixture(scope="module")
def _wn(wordnet):
    return wordnet


class _Terminal:
    def __init__(self, argv, env):
        self.master, slave = pty.openpty()
        os.set_blocking(self.master, False)
        self.proc = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=slave, env=env,
                                     cwd=ROOT, start_new_session=True)
        os.close(slave)
        self.screen = ""

    def read_until(self, text, timeout=90.0):
        deadline = time.monotonic() + timeout
        while text not in _ANSI.sub("", self.screen):
            left = deadline - time.monotonic()
            assert left > 0, f"{text!r} never appeared; screen:\n{_ANSI.sub('', self.screen)[-2000:]}"
            r, _, _ = select.select([self.master], [], [], min(left, 0.5))
            if r:
                try:
                    chunk = os.read(self.master, 65536)
                except OSError:
                    chunk = b""
                if not chunk and self.proc.poll() is not None:
                    raise AssertionError(f"the repl ended; screen:\n{_ANSI.sub('', self.screen)}")
                self.screen += chunk.decode("utf-8", "replace")
                if "\x1b[6n" in chunk.decode("utf-8", "replace"):   # cursor position request
                    os.write(self.master, b"\x1b[1;1R")
        out = _ANSI.sub("", self.screen)
        self.screen = ""
        return out

    def type(self, keys: str):
        os.write(self.master, keys.encode("utf-8"))

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=30)
        os.close(self.master)


def test_terminal_session(tmp_path, _wn):
    kb = tmp_path / "learned.sheets"
    env = dict(os.environ, XDG_DATA_HOME=str(tmp_path / "data"), PYTHONPATH=str(ROOT),
               TERM="xterm", COLUMNS="100", LINES="40")
    term = _Terminal([sys.executable, "-m", "mlnplan", "repl", "--kb", str(kb)], env)
    try:
        term.read_until("you>")
        term.type(":wo")
        time.sleep(1.0)
        term.type("\t")                            # Tab completes the command
        term.read_until("rld")                     # the completion is typed in
        time.sleep(1.0)
        term.type("\r")
        term.read_until("dialogue_kitchen.json: 20 objects")
        term.read_until("you>")
        term.type("where is the fri")
        term.type("\x03")                          # Ctrl-C: the line is dropped, still here
        term.type("the jam is kept in the cupboard\r")
        term.read_until("I will remember that jam")
        term.type("where is the milk?\r")
        assert "where is the fri" not in term.read_until("look in: fridge")
        term.read_until("you>")
        term.type("\x04")                          # Ctrl-D leaves
        term.read_until("Bye.")
        assert term.proc.wait(timeout=60) == 0
    finally:
        term.close()
    assert "sheet: Keep the jam in the cupboard." in kb.read_text(encoding="utf-8")
    assert (tmp_path / "data" / "mlnplan" / "repl_history").exists() is False  # --kb's folder
    assert "where is the milk?" in (tmp_path / "repl_history").read_text(encoding="utf-8")
