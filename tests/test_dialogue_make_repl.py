"""Issue 12's "done when", on exactly the path of ``make repl``: the command its recipe runs,
no options (the default workspace, the knowledge file in ``$XDG_DATA_HOME``, pointed at a
temporary folder), two turns, then a restart. Needs WordNet."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def _wn(wordnet):
    return wordnet


def _make_repl_command():
    """The command ``make repl`` ends with (its last recipe line, ``make -n``), with the
    Makefile's venv replaced by this interpreter's ``mlnplan`` script."""
    out = subprocess.run(["make", "-s", "-n", "repl"], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    argv = shlex.split(out.strip().splitlines()[-1])
    assert Path(argv[0]).name == "mlnplan" and argv[1:] == ["repl"], argv
    script = Path(sys.executable).parent / "mlnplan"
    return ([str(script)] if script.exists() else [sys.executable, "-m", "mlnplan"]) + argv[1:]


def _session(command, data, lines):
    env = dict(os.environ, XDG_DATA_HOME=str(data), PYTHONPATH=str(ROOT))
    r = subprocess.run(command, input="".join(l + "\n" for l in lines), capture_output=True,
                       text=True, cwd=ROOT, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    replies = re.split(r"^you> .*$", r.stdout, flags=re.M)[1:]
    assert len(replies) == len(lines), r.stdout
    return replies


def _plan_objects(reply):
    """Workspace ids the printed plan binds, and the first place to look for the milk."""
    bound = set(re.findall(r"\w+ = (\w+)(?=[;\]]| instead)", reply))
    milk = re.search(r"= milk: not in view, look in: (\w+) ", reply)
    return bound, milk.group(1) if milk else None


def _check_breakfast_plan(reply):
    assert "I would prepare breakfast like this." in reply
    bound, milk_first = _plan_objects(reply)
    assert {"cereal", "bowl"} <= bound, reply          # the workspace's cereal and bowl
    assert bound & {"apple", "banana"}, reply           # one of its fruits
    assert milk_first == "fridge", reply                # milk: not in view, the fridge first


def test_make_repl_breakfast_then_restart(tmp_path, _wn):
    command = _make_repl_command()
    data = tmp_path / "data"
    ask, answer = _session(command, data, ["prepare breakfast", "I want cereal and a fruit"])
    assert "robot: I don't know how to prepare breakfast" in ask
    assert ask.rstrip().endswith("What do you want for breakfast?")
    assert "Thank you. I now know how to prepare breakfast" in answer
    _check_breakfast_plan(answer)
    kept = (data / "mlnplan" / "learned.sheets").read_text(encoding="utf-8")
    assert "sheet: Prepare breakfast." in kept and "step: Prepare cereal." in kept

    [again] = _session(command, data, ["prepare breakfast"])   # a new process: a restart
    assert "What do you want" not in again and "taught in dialogue" in again
    _check_breakfast_plan(again)
