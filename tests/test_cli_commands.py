"""The CLI of the commands-to-rewards system: eval commands, train-commands, ground-command."""

from __future__ import annotations

import json

import pytest

from mlnplan.cli import build_parser, main
from mlnplan.cli.commands import read_state_argument
from mlnplan.errors import DataError
from mlnplan.language.models import WeightedCommand, make_model, save_model

# A hand-made three-room state (new colour indices): room0 blue (bottom), room1 red (top
# left), room2 green (top right); the agent stands in room0 and no block is present.
STATE = ("room,0,0,4,8,0 room,3,0,8,4,4 room,1,4,8,8,4 door,2,4,2,4 door,6,4,6,4 agent,4,2")


def _toy_model(tmp_path):
    """An IBM2 model trained on commands about the machine strings the task model writes."""
    red = ("agentInRoom", "agent", "room", "roomIsRed", "room")
    green = ("agentInRoom", "agent", "room", "roomIsGreen", "room")
    data = []
    for _ in range(10):
        data.append(WeightedCommand.make("go to the red room".split(), [(red, 0.9), (green, 0.1)]))
        data.append(WeightedCommand.make("go to the green room".split(), [(green, 0.9), (red, 0.1)]))
    path = tmp_path / "toy.json"
    save_model(make_model("ibm2").fit(data), path, metadata={"kb": "cleanup.mln"})
    return path


def test_eval_is_a_group_with_a_commands_target():
    parser = build_parser()
    args = parser.parse_args(["eval", "commands", "--data", "x", "--dataset", "expert", "--model", "action"])
    assert args.dataset == "expert" and args.model == "action" and callable(args.run)
    with pytest.raises(SystemExit):
        parser.parse_args(["eval", "commands", "--data", "x", "--dataset", "nope", "--model", "bow"])


def test_eval_without_target_prints_help(capsys):
    assert main(["eval"]) == 2
    assert "commands" in capsys.readouterr().err


def test_ground_command_without_model_says_how_to_train(capsys):
    assert main(["ground-command", "go to the red room", "--state", STATE]) == 2
    err = capsys.readouterr().err
    assert "train-commands" in err and "--model" in err


def test_ground_command_json_shape(tmp_path, capsys):
    model = _toy_model(tmp_path)
    assert main(["ground-command", "go to the red room", "--state", STATE, "--model", str(model), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"tasks", "plan"}
    tasks = out["tasks"]
    assert [set(t) for t in tasks] == [{"task", "probability"}] * len(tasks)
    assert tasks[0]["task"] == "agentInRoom(agent0, room1)"  # the red room
    assert sum(t["probability"] for t in tasks) == pytest.approx(1.0)
    assert [t["probability"] for t in tasks] == sorted((t["probability"] for t in tasks), reverse=True)
    assert out["plan"] and set(out["plan"]) <= {"north", "south", "east", "west"}
    # The green room wins for the other command; the turning robot plans with its own actions.
    assert main(["ground-command", "go to the green room", "--state", STATE, "--model", str(model),
                 "--json", "--action-space", "turning"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tasks"][0]["task"] == "agentInRoom(agent0, room2)"
    assert set(out["plan"]) <= {"turnLeft", "turnRight", "forward"}


def test_ground_command_text_and_state_file(tmp_path, capsys):
    model = _toy_model(tmp_path)
    state_file = tmp_path / "state.txt"
    state_file.write_text("go to the red room\nnorth\n" + STATE + "\n" + STATE + "\n")
    assert read_state_argument(str(state_file)) == STATE
    assert main(["ground-command", "go to the red room", "--state", str(state_file), "--model", str(model)]) == 0
    out = capsys.readouterr().out
    assert "agentInRoom(agent0, room1)" in out.splitlines()[0]
    assert "plan (" in out


def test_state_argument_errors(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("nothing here\n")
    with pytest.raises(DataError):
        read_state_argument(str(empty))
    with pytest.raises(DataError):
        read_state_argument("not-a-state")


def test_ground_command_rejects_a_broken_model_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    assert main(["ground-command", "go", "--state", STATE, "--model", str(bad)]) == 2
    assert "train-commands" in capsys.readouterr().err


@pytest.mark.shared
def test_train_then_ground_on_shared_data(shared_data, tmp_path, capsys):
    out_path = tmp_path / "expert.json"
    assert main(["train-commands", "--data", str(shared_data), "--dataset", "expert", "--model", "bow",
                 "-o", str(out_path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["instances"] == 118 and summary["kb"] == "cleanup_expert.mln"
    assert out_path.exists() and not list(tmp_path.glob(".tmp-*"))
    start = (shared_data / "commandsToTasks" / "jerryNormalNoNoiseNoDups" / "blockToLeft_1.txt")
    assert main(["ground-command", "move bag to green room", "--state", str(start),
                 "--model", str(out_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tasks"][0]["task"] == "blockInRoom(block0, room1)"  # the green room
    assert out["plan"]


@pytest.mark.shared
def test_eval_commands_json(shared_data, capsys):
    assert main(["eval", "commands", "--data", str(shared_data / "commandsToTasks"), "--dataset", "expert",
                 "--model", "ibm2", "--limit", "16", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"dataset", "model", "accuracy", "correct", "total", "seconds", "protocol", "variant",
                        "train", "evaluation"}
    assert (out["evaluation"], out["train"], out["variant"], out["protocol"]) == \
        ("leave-one-out", "expert", "paper", "merged")
    assert out["dataset"] == "expert" and out["model"] == "ibm2" and out["total"] == 16
    assert out["accuracy"] == pytest.approx(out["correct"] / out["total"], abs=1e-6)


def test_eval_commands_bad_data_folder(tmp_path, capsys):
    assert main(["eval", "commands", "--data", str(tmp_path), "--dataset", "expert", "--model", "bow"]) == 2
    assert "no commandsToTasks data" in capsys.readouterr().err


# --- QA findings R1-R4: bad paths and counts are usage errors, never tracebacks -------------

def test_model_paths_that_are_folders_or_missing_are_clear_errors(tmp_path, capsys):
    folder = tmp_path / "dir.json"
    folder.mkdir()
    for model in (folder, tmp_path / "none.json"):
        assert main(["ground-command", "go", "--state", STATE, "--model", str(model)]) == 2
        err = capsys.readouterr().err
        assert str(model) in err and "Traceback" not in err
    assert "is a folder" in str(pytest.raises(Exception, _save_into, folder).value)


def _save_into(path):
    model = make_model("bow").fit([WeightedCommand(tokens=("go",), machines=(("agentInRoom",),),
                                                   weights=(1.0,))])
    save_model(model, path)


def test_unwritable_model_file_is_a_model_file_error(tmp_path):
    from mlnplan.errors import ModelFileError

    with pytest.raises(ModelFileError, match="cannot write"):
        _save_into(tmp_path / "no-such-folder" / "m.json")


@pytest.mark.parametrize("argv", [
    ["ground-command", "go", "--state", STATE, "--top", "0"],
    ["ground-command", "go", "--state", STATE, "--top", "-1"],
    ["eval", "commands", "--data", ".", "--dataset", "expert", "--model", "bow", "--limit", "0"],
])
def test_counts_below_one_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "must be at least 1" in capsys.readouterr().err


def test_eval_progress_off_a_terminal_is_a_periodic_line(monkeypatch, capsys):
    # issue 8.15: off a terminal `mlnplan eval commands` printed nothing for minutes
    import time as _time

    from mlnplan.cli import commands

    clock = [100.0]
    monkeypatch.setattr(_time, "monotonic", lambda: clock[0])
    monkeypatch.setattr(commands.sys.stderr, "isatty", lambda: False, raising=False)
    update, close = commands._progress_bar("expert bow")
    for done in range(1, 31):
        clock[0] += 1.5                        # one fold every 1.5 s: 45 s in all
        update(done, 30)
    close()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "expert bow: 7/30 tests (23%), 10 s, about 34 s left"
    assert lines[-1] == "expert bow: 30/30 tests (100%), 45 s"
    assert len(lines) == 5                      # at 10.5, 21, 31.5, 42 s and the end


@pytest.mark.shared
def test_eval_commands_prints_progress_on_stderr(shared_data, capsys, monkeypatch):
    from mlnplan.cli import commands

    monkeypatch.setattr(commands, "PROGRESS_EVERY", 0.0)
    assert main(["eval", "commands", "--data", str(shared_data), "--dataset", "amt-simplified",
                 "--model", "bow", "--limit", "3"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("amt-simplified bow (leave-one-out): ") and "(" in captured.out
    err = captured.err.splitlines()
    assert [e.split(" tests")[0] for e in err] == [f"amt-simplified bow: {k}/3" for k in (1, 2, 3)]


def test_cli_variants_are_the_evaluations():
    from mlnplan.cli.commands import _VARIANTS
    from mlnplan.rewards.evaluation import VARIANTS

    assert _VARIANTS == tuple(VARIANTS)


@pytest.mark.parametrize("argv, message", [
    (["--model", "action", "--variant", "wordnet"], "not 'action'"),
    (["--model", "bow", "--train-on", "expert"], "the test set itself"),
    (["--model", "action", "--variant", "features"], "not 'action'"),
])
def test_eval_commands_bad_variant_or_transfer_is_a_clear_error(argv, message, capsys):
    # checked before the data is read, so no data is needed
    assert main(["eval", "commands", "--data", ".", "--dataset", "expert", *argv]) == 2
    assert message in capsys.readouterr().err


def test_features_variant_needs_a_kb_with_command_predicates(tmp_path, capsys):
    assert main(["train-commands", "--data", ".", "--dataset", "expert", "--model", "ibm2", "--variant",
                 "features", "--kb", "kb/cleanup_expert.mln", "-o", str(tmp_path / "m.json")]) == 2
    assert "declares no command predicates" in capsys.readouterr().err
    assert not (tmp_path / "m.json").exists()


@pytest.mark.shared
def test_eval_commands_cross_study_transfer(shared_data, capsys):
    assert main(["eval", "commands", "--data", str(shared_data), "--dataset", "amt-original", "--model", "bow",
                 "--train-on", "expert-md", "--variant", "backoff", "--limit", "24", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["evaluation"], out["train"], out["variant"], out["total"]) == \
        ("trained on expert-md", "expert-md", "backoff", 24)
    assert out["accuracy"] == pytest.approx(out["correct"] / 24, abs=1e-6)
    assert main(["eval", "commands", "--data", str(shared_data), "--dataset", "amt-original", "--model", "bow",
                 "--train-on", "expert-md", "--limit", "24"]) == 0
    assert capsys.readouterr().out.startswith("amt-original bow (trained on expert-md): ")


@pytest.mark.shared
def test_train_with_command_features_then_ground(shared_data, tmp_path, capsys):
    """A features model keeps its learned preference weights; ground-command grounds with them, and
    refuses a knowledge base whose preferences are not the ones it learned."""
    path = tmp_path / "features.json"
    assert main(["train-commands", "--data", str(shared_data), "--dataset", "expert-md", "--model", "ibm2",
                 "--variant", "features", "-o", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["kb"] == "cleanup_expert_mentions.mln" and summary["variant"] == "features"
    saved = json.loads(path.read_text())["metadata"]["features"]
    assert saved["relatedness"] == "wordnet" and len(saved["preferences"]) == 3
    assert all(p["weight"] > 0.5 for p in saved["preferences"])  # learned, not the file's 0
    plain = tmp_path / "plain.json"
    assert main(["train-commands", "--data", str(shared_data), "--dataset", "expert-md", "--model", "ibm2",
                 "--variant", "wordnet", "-o", str(plain)]) == 0
    capsys.readouterr()
    start = shared_data / "commandsToTasks" / "allTurkTrain" / "star2tan_1.txt"
    answers = {}
    for name, model in (("features", path), ("wordnet", plain)):
        assert main(["ground-command", "take the chair to the green room", "--state", str(start), "--colours",
                     "old", "--model", str(model), "--json"]) == 0
        answers[name] = {t["task"]: t["probability"] for t in json.loads(capsys.readouterr().out)["tasks"]}
    # room0 is the green room: the command names the block and names room0 last, and both
    # learned weights are positive, so moving the block there is more probable with them
    goal = "blockInRoom(block0, room0)"
    assert answers["features"][goal] > answers["wordnet"][goal] + 0.01
    assert max(answers["features"], key=answers["features"].get) == goal
    import shutil
    from pathlib import Path

    for name in ("cleanup.mln", "cleanup_expert.mln", "command_features.mln"):
        shutil.copy(Path(__file__).resolve().parents[1] / "kb" / name, tmp_path / name)
    other = tmp_path / "other.mln"
    other.write_text('#include "cleanup_expert.mln"\n#include "command_features.mln"\n'
                     "0 asks(h) ^ goalAgentInRoom(h, a, r) ^ mentions(b)\n")
    assert main(["ground-command", "take the chair to the green room", "--state", str(start), "--colours", "old",
                 "--model", str(path), "--kb", str(other)]) == 2
    assert "not the preference formulas" in capsys.readouterr().err
