"""The CLI's front door: help, unknown commands, errors without tracebacks, closed pipes."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mlnplan.cli import main


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().err


def test_every_group_registers_its_commands():
    from mlnplan.cli import build_parser

    text = build_parser().format_help()
    for name in ("query", "check", "learn", "parse", "senses", "eval", "train-commands",
                 "ground-command"):
        assert name in text


def test_missing_file_is_an_error_not_a_traceback(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.mln")]) == 2
    err = capsys.readouterr().err
    assert "nope.mln" in err and "Traceback" not in err


def test_closed_pipe_is_not_a_traceback(tmp_path):
    """`mlnplan ... | head`: the reader is gone before the first write (we close our end of the
    pipe at once), so every write fails with EPIPE; the CLI must stop quietly."""
    model = tmp_path / "m.mln"
    model.write_text("P(t)\nt = {A, B, C}\n1 P(x)\n")
    proc = subprocess.Popen([sys.executable, "-m", "mlnplan", "query", str(model), "-q", "P"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141  # as a shell reports SIGPIPE
    assert "Traceback" not in err and "BrokenPipe" not in err


def test_a_very_long_offending_line_is_shown_as_a_window_around_the_error():
    from mlnplan.errors import MLNSyntaxError

    line = "1 " + " ^ ".join(f"P{i}(x)" for i in range(2000)) + " ^ ^ Q(x)"
    col = line.index("^ ^") + 3
    err = MLNSyntaxError("unexpected '^'", file="m.mln", line=3, column=col, text=line)
    shown, caret = str(err).splitlines()[1:3]
    assert len(shown) < 120 and shown.strip().startswith("...")
    assert shown[caret.index("^")] == "^"          # the caret still points at the culprit
    short = MLNSyntaxError("x", line=1, column=3, text="a b c")
    assert str(short).splitlines()[1:] == ["    a b c", "      ^"]


def test_interrupt_at_any_point_of_a_run_is_one_line_and_status_130(tmp_path):
    """Issue 8.11: SIGINT during start-up (`timeout -s INT 0.5 mlnplan query ...`) printed a
    KeyboardInterrupt traceback. Real subprocesses, interrupted while importing, grounding and
    enumerating 2^21 worlds. (The first tens of milliseconds, while Python itself starts and
    before any mlnplan code runs, are Python's: a signal there is skipped, not judged.)"""
    import signal
    import time

    model = tmp_path / "slow.mln"
    model.write_text("person = {1,...,20}\nSmokes(person)\nAll(person)\n1.1 Smokes(x) => All(1)\n")
    script = Path(sys.executable).parent / "mlnplan"
    argv = [str(script)] if script.exists() else [sys.executable, "-m", "mlnplan"]
    import mlnplan

    package = str(Path(mlnplan.__file__).resolve().parent)  # a frame of ours names this folder
    interrupted = 0
    for delay in (0.15, 0.3, 0.5, 0.8, 1.3, 2.0):
        proc = subprocess.Popen([*argv, "query", str(model), "-q", "Smokes(1)"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
        if "Traceback" in err and package not in err:
            continue  # landed in Python's own start-up (site, .pth files), before mlnplan runs
        if proc.returncode == -signal.SIGINT and not err:
            continue  # landed before Python installed its own handler (a loaded machine)
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, (delay, err)
        if proc.returncode == 0:          # finished before the signal (a fast machine)
            assert "Smokes(1)" in out
            continue
        assert proc.returncode == 130, (delay, proc.returncode, err)
        assert err in ("mlnplan: interrupted\n", "mlnplan query: interrupted\n"), (delay, err)
        interrupted += 1
    assert interrupted >= 3


def test_an_import_error_caused_by_an_interrupt_is_reported_as_an_interrupt(monkeypatch, capsys):
    # numpy re-raises a KeyboardInterrupt inside its C extension's import as an ImportError
    import mlnplan.cli as cli

    def broken_import(command=None):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise ImportError("numpy: the C-extensions failed to import") from exc

    monkeypatch.setattr(cli, "build_parser", broken_import)
    assert cli.main(["query", "x.mln"]) == 130
    assert capsys.readouterr().err == "mlnplan: interrupted\n"

    def plain_import_error(command=None):
        raise ImportError("no module named nothing")

    monkeypatch.setattr(cli, "build_parser", plain_import_error)
    with pytest.raises(ImportError, match="nothing"):
        cli.main(["query", "x.mln"])


def test_interrupt_a_library_turns_into_an_import_error_is_still_one_line(monkeypatch, capsys):
    """SIGINT inside numpy's C-extension import surfaced as numpy's ImportError ("Original
    error was: PyCapsule_Import could not import module 'datetime'") with no KeyboardInterrupt
    in its chain, and the CLI printed that traceback (seen in a run of the test above)."""
    import signal

    import mlnplan.cli as cli

    def parser_whose_import_is_interrupted(command=None):
        lost = False
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
        except KeyboardInterrupt:
            lost = True          # what numpy's C code does: the interrupt becomes another error
        assert lost
        raise ImportError("PyCapsule_Import could not import module \"datetime\"")

    previous = signal.getsignal(signal.SIGINT)
    monkeypatch.setattr(cli, "build_parser", parser_whose_import_is_interrupted)
    monkeypatch.setattr(cli, "_SIGINT_SEEN", False)
    try:
        assert cli._main(["query", "x.mln"]) == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert capsys.readouterr().err == "mlnplan: interrupted\n"


@pytest.mark.parametrize("argv, command, hint", [
    (["query", "m.mln", "--query", "Cancer"], "mlnplan query", "--query: did you mean --queries?"),
    (["eval", "commands", "--data", "x", "--dataset", "expert", "--model", "bow", "--trainon", "expert-md"],
     "mlnplan eval commands", "--trainon: did you mean --train-on?"),
    (["plan", "Boil water.", "--wrld=w.json"], "mlnplan plan", "--wrld: did you mean --world?"),
    (["query", "m.mln", "stray"], "mlnplan query", None),
])
def test_unknown_arguments_are_reported_by_the_sub_command_with_close_options(argv, command, hint, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: {command} ")  # the sub-command's usage, not the top level's
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"{command}: error: unrecognized arguments: ")
    assert (hint in last) if hint else "did you mean" not in last
