"""Loading the RSS 2015 command data sets (the ``commandsToTasks`` folder).

Every instance file holds the English command (line 1), the demonstration's actions (line 2,
comma-separated) and the visited states (one state line each, the start state first). The
label (ground-truth grounded task) follows from the file-name prefix. The data itself is not
shipped with mlnplan (it has no licence); point ``data`` at the folder that holds it.

Data set names:

===================  ================================  ===============
name                 folder                            colour indices
===================  ================================  ===============
``amt-simplified``   ``allTurkTrainLimitedCommand/``   old
``amt-original``     ``allTurkTrain/``                 old
``amt-novel``        ``allTurkTrain/`` + NE states     old (NE: new)
``expert``           ``jerryNormalNoNoiseNoDups/``     new
``expert-md``        ``jerryNormalNoNoise/``           new
===================  ================================  ===============

The AMT study has two lifted tasks (``kb/cleanup.mln``), the expert study adds the two-part
task (``kb/cleanup_expert.mln``); :attr:`DatasetSpec.kb` names the knowledge base.

Example
-------
>>> DATASETS["amt-original"].folder
'allTurkTrain'
>>> label_for("star2tan_3")
'blockInRoom(block0, room0)'
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from mlnplan.errors import DataError
from mlnplan.language.tokenize import tokenize_command

__all__ = [
    "DatasetSpec", "SHOWN_NAMES", "CommandInstance", "NovelTest", "DATASETS", "LABELS", "label_for",
    "family_of", "resolve_data_root", "load_dataset", "load_novel_tests",
]


@dataclass(frozen=True)
class DatasetSpec:
    """Where a data set lives and how its states are written."""

    name: str
    folder: str
    colours: str          # "old" or "new" colour index list
    kb: str               # task knowledge base of the study (its lifted tasks)
    novel: bool = False   # evaluated on the novel-environment states
    shown: tuple = ()     # (predicate, the name the study's participants saw), see SHOWN_NAMES


#: What the AMT workers saw (the data README, "AMT environment and shown colour names", and the
#: released code's note "orange -> red, tan -> green, teal -> blue"): the internal red room was
#: drawn orange, green tan, blue teal, and the yellow chair as a star. The expert study's
#: participants saw the internal names. A study's machine language names what its participants
#: saw (:func:`mlnplan.rewards.tasks.machine_tokens`, ``names``); within one study this is a
#: renaming of machine words and changes no probability.
SHOWN_NAMES: dict[str, tuple[tuple[str, str], ...]] = {
    "amt": (("roomIsRed", "roomIsOrange"), ("roomIsGreen", "roomIsTan"), ("roomIsBlue", "roomIsTeal"),
            ("shapeChair", "shapeStar")),
    "expert": (),
}

DATASETS: dict[str, DatasetSpec] = {
    "amt-simplified": DatasetSpec("amt-simplified", "allTurkTrainLimitedCommand", "old", "cleanup.mln",
                                  shown=SHOWN_NAMES["amt"]),
    "amt-original": DatasetSpec("amt-original", "allTurkTrain", "old", "cleanup.mln", shown=SHOWN_NAMES["amt"]),
    "amt-novel": DatasetSpec("amt-novel", "allTurkTrain", "old", "cleanup.mln", novel=True,
                             shown=SHOWN_NAMES["amt"]),
    "expert": DatasetSpec("expert", "jerryNormalNoNoiseNoDups", "new", "cleanup_expert.mln"),
    "expert-md": DatasetSpec("expert-md", "jerryNormalNoNoise", "new", "cleanup_expert.mln"),
}

#: Ground-truth grounded task of every file prefix (from the data set's README).
LABELS: dict[str, str] = {
    "agent2orange": "agentInRoom(agent0, room1)",
    "agent2tan": "agentInRoom(agent0, room0)",
    "agent2teal": "agentInRoom(agent0, room2)",
    "star2orange": "blockInRoom(block0, room1)",
    "star2tan": "blockInRoom(block0, room0)",
    "star2teal": "blockInRoom(block0, room2)",
    "agentToLeft": "agentInRoom(agent0, room1)",
    "agentToBottom": "agentInRoom(agent0, room0)",
    "blockToBottom": "blockInRoom(block0, room0)",
    "blockToLeft": "blockInRoom(block0, room1)",
    "blockToRight": "blockInRoom(block0, room2)",
    "block1ToBottom": "blockInRoom(block1, room0)",
    "block1ToRight": "blockInRoom(block1, room2)",
    "agent2LNblock2R": "agentInRoom(agent0, room1) blockInRoom(block0, room2)",
    "agent2RNblock2L": "agentInRoom(agent0, room2) blockInRoom(block0, room1)",
}

_NAME = re.compile(r"^(?P<family>[A-Za-z0-9]+?)_(?P<index>\d+)$")


@dataclass(frozen=True)
class CommandInstance:
    """One (command, demonstration) file.

    Attributes
    ----------
    name : str
        File stem, e.g. ``"agent2orange_3"``.
    family : str
        The prefix (``"agent2orange"``); the command family of the NE protocol.
    command : str
        Line 1, stripped.
    tokens : tuple of str
        The command tokenised by :func:`~mlnplan.language.tokenize.tokenize_command`.
    actions : tuple of str
        The demonstration.
    states : tuple of str
        The state lines, start first (``len(actions) + 1`` of them).
    colours : str
        Colour index list of the state lines (``"old"`` or ``"new"``).
    label : str
        The ground-truth grounded task.
    """

    name: str
    family: str
    command: str
    tokens: tuple[str, ...]
    actions: tuple[str, ...]
    states: tuple[str, ...]
    colours: str
    label: str

    @property
    def start(self) -> str:
        """The start state line."""
        return self.states[0]


@dataclass(frozen=True)
class NovelTest:
    """One novel-environment start state of ``novel_environments.json`` (new colour indices)."""

    name: str
    family: str
    state: str
    goal: str


def family_of(name: str) -> str:
    """The prefix of a file stem: ``"agent2tan_12"`` -> ``"agent2tan"``."""
    match = _NAME.match(name)
    if not match:
        raise DataError(f"instance file name {name!r} is not <prefix>_<number>")
    return match.group("family")


def label_for(name: str) -> str:
    """The ground-truth grounded task of a file stem."""
    family = family_of(name)
    try:
        return LABELS[family]
    except KeyError:
        raise DataError(f"no label for file prefix {family!r} (known: {', '.join(sorted(LABELS))})") from None


def resolve_data_root(path) -> Path:
    """The ``commandsToTasks`` folder, given it or the folder that holds it.

    Raises
    ------
    DataError
        When neither ``path`` nor ``path/commandsToTasks`` holds any data set folder.
    """
    p = Path(path).expanduser()
    folders = {spec.folder for spec in DATASETS.values()}
    for cand in (p, p / "commandsToTasks"):
        if cand.is_dir() and any((cand / f).is_dir() for f in folders):
            return cand
    raise DataError(
        f"{p}: no commandsToTasks data here (expected one of {', '.join(sorted(folders))} "
        f"in it or in {p / 'commandsToTasks'})")


def _spec(dataset: str) -> DatasetSpec:
    try:
        return DATASETS[dataset]
    except KeyError:
        raise DataError(f"unknown data set {dataset!r}; known: {', '.join(DATASETS)}") from None


def _read_instance(path: Path, colours: str) -> CommandInstance:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError as exc:
        raise DataError(f"{path}: not UTF-8 text ({exc})") from None
    if len(lines) < 3:
        raise DataError(f"{path}: expected a command, an action line and state lines, got {len(lines)} lines")
    command = lines[0].strip()
    actions = tuple(a.strip() for a in lines[1].split(",") if a.strip())
    states = tuple(s.strip() for s in lines[2:] if s.strip())
    if len(states) != len(actions) + 1:
        raise DataError(f"{path}: {len(actions)} actions but {len(states)} states (expected actions + 1)")
    name = path.stem
    return CommandInstance(
        name=name, family=family_of(name), command=command, tokens=tuple(tokenize_command(command)),
        actions=actions, states=states, colours=colours, label=label_for(name),
    )


def _sort_key(name: str):
    match = _NAME.match(name)
    return (match.group("family"), int(match.group("index"))) if match else (name, 0)


def load_dataset(data, dataset: str) -> list[CommandInstance]:
    """All instances of ``dataset`` under ``data``, sorted by (prefix, number).

    Example
    -------
    >>> load_dataset("/nonexistent", "expert")
    Traceback (most recent call last):
    ...
    mlnplan.errors.DataError: /nonexistent: no commandsToTasks data here (expected one of ...
    """
    spec = _spec(dataset)
    root = resolve_data_root(data)
    folder = root / spec.folder
    if not folder.is_dir():
        raise DataError(f"{folder}: data set folder of {dataset!r} is missing")
    files = sorted(folder.glob("*.txt"), key=lambda p: _sort_key(p.stem))
    if not files:
        raise DataError(f"{folder}: no instance files (*.txt)")
    return [_read_instance(p, spec.colours) for p in files]


def load_novel_tests(data) -> dict[str, list[NovelTest]]:
    """The novel-environment tests of ``novel_environments.json``, by command family."""
    root = resolve_data_root(data)
    path = root / "novel_environments.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataError(f"{path}: missing (needed for the amt-novel data set)") from None
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: not JSON ({exc})") from None
    out: dict[str, list[NovelTest]] = {}
    try:
        for t in doc["tests"]:
            out.setdefault(t["family"], []).append(
                NovelTest(name=t["name"], family=t["family"], state=t["state"].strip(), goal=t["goal"].strip()))
    except (KeyError, TypeError) as exc:
        raise DataError(f"{path}: unexpected layout ({exc})") from None
    return out
