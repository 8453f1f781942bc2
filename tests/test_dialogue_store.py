"""Persistence without loss: the knowledge file is written atomically, a process killed
(SIGKILL) mid-write leaves the previous file whole, and the next start knows everything
learned before. The kills are of real `mlnplan repl` subprocesses. Needs WordNet."""

import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT

WORLD = ROOT / "examples" / "plans" / "breakfast.json"

#: Runs `mlnplan repl` after making the atomic write stop where a crash would hurt: after the
#: temporary file is written (os.replace) or before it is flushed to disk (os.fsync); the
#: parent kills the process there with SIGKILL.
PAUSING = """
import os, sys, time
where, marker = sys.argv[1], sys.argv[2]
original = getattr(os, where)
def paused(*args):
    open(marker, "w").close()
    time.sleep(120)
    return original(*args)
setattr(os, where, paused)
from mlnplan.cli import main
sys.exit(main(sys.argv[3:]))
"""


@pytest.fixture(scope="module")
def _wn(wordnet):
    return wordnet


def _env(tmp_path):
    env = dict(os.environ)
    env["XDG_DATA_HOME"] = str(tmp_path / "data")
    env["PYTHONPATH"] = str(ROOT)
    return env


def _repl(tmp_path, kb, script: str) -> str:
    out = subprocess.run([sys.executable, "-m", "mlnplan", "repl", "--kb", str(kb), "--world",
                          str(WORLD)], input=script, capture_output=True, text=True,
                         env=_env(tmp_path), timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_store_round_trip_and_default_path(tmp_path, monkeypatch, _wn):
    from mlnplan.dialogue.store import KnowledgeStore, default_store_path
    from mlnplan.plans.sheets import Frame, RoleFiller, Sheet

    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert default_store_path() == tmp_path / "mlnplan" / "learned.sheets"
    store = KnowledgeStore()
    assert store.load() == ()
    fact = Sheet("Keep the jam in the cupboard.", Frame("Storing", (
        ("obj_to_be_stored", RoleFiller("jam.n.01")), ("location", RoleFiller("cupboard.n.01")))))
    store.save((fact,))
    assert KnowledgeStore().load() == (fact,)
    # a sheet another process added since this one read the file is kept
    other = KnowledgeStore()
    other.load()
    fact2 = Sheet("Keep the tea in the cupboard.", Frame("Storing", (
        ("obj_to_be_stored", RoleFiller("tea.n.01")), ("location", RoleFiller("cupboard.n.01")))))
    other.save((fact, fact2))
    assert store.save((fact,)) == (fact, fact2)
    assert store.save(()) == (fact2,)    # this one's own sheet, taken back (:undo), goes


def test_a_file_that_does_not_read_is_never_overwritten(tmp_path, capsys, _wn):
    from mlnplan.cli import main
    from mlnplan.dialogue.store import KnowledgeStore
    from mlnplan.errors import SheetFormatError

    kb = tmp_path / "learned.sheets"
    kb.write_text("sheet: Make tea.\nframe: Cooking obj_to_be_cooked=tea\n", encoding="utf-8")
    assert main(["repl", "--kb", str(kb)]) == 2
    assert "learned.sheets:2" in capsys.readouterr().err
    assert kb.read_text(encoding="utf-8").startswith("sheet: Make tea.")
    with pytest.raises(SheetFormatError):
        KnowledgeStore(kb).load()


def _teach_breakfast(kb):
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.dialogue.store import KnowledgeStore
    from mlnplan.plans import load_world

    d = Dialogue(load_world(WORLD))
    d.turn("prepare breakfast")
    assert d.turn("I want cereal and a fruit").kind == "learned"
    KnowledgeStore(kb).save(d.state.learned)


def test_killed_mid_write_keeps_the_previous_file(tmp_path, _wn):
    kb = tmp_path / "learned.sheets"
    _teach_breakfast(kb)
    before = kb.read_bytes()
    assert b"sheet: Prepare breakfast." in before
    for where in ("fsync", "replace"):   # before the data is on disk; before the rename
        marker = tmp_path / f"paused-{where}"
        proc = subprocess.Popen(
            [sys.executable, "-c", PAUSING, where, str(marker), "repl", "--kb", str(kb),
             "--world", str(WORLD)], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, env=_env(tmp_path), cwd=ROOT)
        proc.stdin.write(b"the jam is kept in the cupboard\n")
        proc.stdin.flush()
        deadline = time.monotonic() + 240
        while not marker.exists():
            assert proc.poll() is None, "the repl ended before it wrote"
            assert time.monotonic() < deadline, "the repl never reached the write"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
        assert kb.read_bytes() == before          # the previous file, whole
        leftovers = [p for p in tmp_path.iterdir() if p.name.startswith(".learned.sheets.")]
        assert leftovers                            # the write had begun (its temporary file)
        for p in leftovers:
            p.unlink()

    # the next start loads everything learned before
    out = _repl(tmp_path, kb, "prepare breakfast\n")
    assert "I would prepare breakfast like this." in out and "What do you want" not in out
    assert "look in: fridge" in out
