"""Sub-commands of the commands-to-reward-functions system (RSS 2015).

* ``mlnplan eval commands --data PATH --dataset D --model bow|ibm2|action [--json]``:
  leave-one-out accuracy (Tables I and II); with ``--train-on D2``, cross-study transfer (trained
  on all of D2, tested on every command of D); ``--variant`` for the models with backoffs;
* ``mlnplan train-commands --data PATH --dataset D --model bow|ibm2 -o MODEL``: train on a whole
  data set and save the model (JSON);
* ``mlnplan ground-command "COMMAND" --state STATE --model MODEL [--json]``: the most probable
  reward functions of a command in a state, and the plan the agent follows.

``eval`` is a group: other systems add their own targets to it with :func:`eval_targets`.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from mlnplan.cli.options import add_input_limit, positive_int
from mlnplan.errors import DataError, ModelNotTrainedError

_DATASETS = ("amt-simplified", "amt-original", "amt-novel", "expert", "expert-md")
_EVAL_MODELS = ("bow", "ibm2", "action")
_LANGUAGE_MODELS = ("bow", "ibm2")
_VARIANTS = ("paper", "backoff", "wordnet", "features")  # mlnplan.rewards.evaluation.VARIANTS (a test checks)


def eval_targets(subparsers) -> argparse._SubParsersAction:
    """The sub-parsers of the ``eval`` group, creating the group on first use.

    Any CLI module can add an evaluation target with
    ``eval_targets(subparsers).add_parser("plans", ...)``.
    """
    parser = subparsers.choices.get("eval")
    if parser is None:
        parser = subparsers.add_parser(
            "eval", help="evaluate a system on its data (see `mlnplan eval TARGET --help`)",
            description="Evaluation protocols, one target per system.")
        targets = parser.add_subparsers(dest="target", metavar="TARGET")
        parser._mlnplan_targets = targets
        parser.set_defaults(run=lambda args: _no_target(parser))
    return parser._mlnplan_targets


def _add_training_options(p, *, models) -> None:
    """``--data``, ``--dataset``, ``--model`` and ``--weighting``, shared by ``eval commands``
    and ``train-commands``."""
    p.add_argument("--data", required=True, help="the commandsToTasks folder or the folder holding it")
    p.add_argument("--dataset", required=True, choices=_DATASETS)
    p.add_argument("--model", required=True, choices=models)
    p.add_argument("--weighting", default="posterior", choices=("posterior", "original"),
                   help="training weights of machine strings: IRL posterior P(m|s,b) (default) or "
                        "the released code's (full grounded-task weight per constraint set)")
    _add_kb_option(p, default_text="the data set's: kb/cleanup.mln, or kb/cleanup_expert.mln for the expert "
                                   "data (with --variant features: kb/cleanup_mentions.mln, kb/cleanup_expert_mentions.mln)")
    p.add_argument("--variant", default="paper", choices=_VARIANTS,
                   help="the language model as the paper's (default) or with backoffs for what the "
                        "training commands never had: backoff (the word a machine word names, smoothed "
                        "lengths), wordnet (WordNet relatedness), features (wordnet plus the command "
                        "features of kb/command_features.mln, their weights learned by the engine)")
    p.add_argument("--machine-order", default="parts", choices=("parts", "original", "task"),
                   help="how machine strings list the binding constraints: by the goal's objects for "
                        "a task of several parts, so that swapped two-part tasks differ, else as the "
                        "released code (parts, the default); always as the released code (original); "
                        "always by the goal's objects (task)")
    p.add_argument("--machine-names", default="shown", choices=("shown", "internal"),
                   help="colour and shape names in machine strings: those the study's participants "
                        "saw (default; the AMT workers saw red as orange, green as tan, blue as teal, "
                        "the chair as a star) or the knowledge base's")


def _add_kb_option(p, *, default_text: str) -> None:
    p.add_argument("--kb", default=None, metavar="FILE.mln",
                   help=f"the task knowledge base (lifted tasks, preferences); default: {default_text}")


def _no_target(parser) -> int:
    parser.print_help(sys.stderr)
    return 2


def register(subparsers) -> None:
    """Add ``eval commands``, ``train-commands`` and ``ground-command``."""
    targets = eval_targets(subparsers)
    p = targets.add_parser(
        "commands", help="leave-one-out accuracy of command grounding (RSS 2015 Tables I and II)",
        description="Leave-one-out accuracy: train on all instances but one, ground the held-out "
                    "command in its start state (amt-novel: in the 3 novel states of its family).")
    _add_training_options(p, models=_EVAL_MODELS)
    p.add_argument("--limit", type=positive_int, default=None, metavar="N",
                   help="use only N evenly spaced instances (a quick run)")
    p.add_argument("--protocol", default="merged", choices=("merged", "paper"),
                   help="merged (default): one reward function per set of goal atoms, compared as "
                        "sets, ties at random; paper: labels compared as strings, ties as the "
                        "released code breaks them")
    p.add_argument("--tie-break", default=None, choices=("random", "original", "original-java7"),
                   help="exact ties between the most probable tasks: at random, seeded per test, "
                        "or as the released Java code (its Java 8 / Java 7 HashMap order); "
                        "default: the protocol's")
    p.add_argument("--train-on", default=None, choices=_DATASETS, metavar="DATASET",
                   help="cross-study transfer: train on all of DATASET (its own knowledge base and "
                        "machine names) and ground every command of --dataset in its start state, "
                        "instead of leave-one-out; e.g. --train-on expert-md --dataset amt-original")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_eval)

    p = subparsers.add_parser(
        "train-commands", help="train a command language model on a data set and save it",
        description="Train a language model on every instance of a data set (IRL weights from the "
                    "demonstrations) and write it as JSON for `mlnplan ground-command --model`.")
    _add_training_options(p, models=_LANGUAGE_MODELS)
    p.add_argument("-o", "--output", required=True, metavar="MODEL", help="where to write the model (JSON)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(run=run_train)

    p = subparsers.add_parser(
        "ground-command", help="ground an English command to reward functions in a state",
        description="The most probable reward functions (grounded tasks) of COMMAND in STATE, with "
                    "probabilities, and the plan the agent follows for the most probable one.")
    p.add_argument("text", metavar="COMMAND", help='e.g. "bring the star to the orange room"')
    p.add_argument("--state", required=True,
                   help="a state line (rooms, doors, blocks, agent) or a file holding one")
    p.add_argument("--colours", default="new", choices=("new", "old"),
                   help="colour index list of the state line (default: new)")
    p.add_argument("--model", default=None, metavar="MODEL",
                   help="a model saved by `mlnplan train-commands`; without one the command "
                        "stops and says how to train one")
    _add_kb_option(p, default_text="the one the model was trained with")
    p.add_argument("--action-space", default="cardinal", choices=("cardinal", "turning"),
                   help="plan with north/south/east/west (default) or turnLeft/turnRight/forward")
    add_input_limit(p)
    p.add_argument("--top", type=positive_int, default=5, metavar="N",
                   help="how many tasks to print (text output, default 5)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_ground)


# ---------------------------------------------------------------------------------- eval


def _kb(value):
    """``--kb``: None (the default), or a file that must exist and parse (errors before any work)."""
    if value is None:
        return None
    from mlnplan.rewards.kb import load_task_model

    if not os.path.isfile(value):
        raise DataError(f"--kb {value}: no such file")
    load_task_model(os.path.abspath(value))
    return os.path.abspath(value)


PROGRESS_EVERY = 10.0
"""Seconds between two progress lines when stderr is not a terminal."""


def _progress_bar(desc: str):
    """A ``progress(done, total)`` callback: a tqdm bar on stderr when it is a terminal;
    otherwise (a log, a pipe, CI) one line ``DESC: done/total tests (P%), S s, about R s left``
    on stderr at most every :data:`PROGRESS_EVERY` seconds, and one when the last test is done."""
    import time

    start = time.monotonic()
    state = {"bar": None, "last": start}
    terminal = sys.stderr.isatty()

    def update(done: int, total: int) -> None:
        now = time.monotonic()
        if terminal:
            if state["bar"] is None:
                from tqdm import tqdm

                state["bar"] = tqdm(total=total, desc=desc, file=sys.stderr, leave=False)
            bar = state["bar"]
            bar.update(done - bar.n)
            return
        if done < total and now - state["last"] < PROGRESS_EVERY:
            return
        state["last"] = now
        spent = now - start
        left = f", about {spent / done * (total - done):.0f} s left" if 0 < done < total else ""
        print(f"{desc}: {done}/{total} tests ({100 * done / max(total, 1):.0f}%), "
              f"{spent:.0f} s{left}", file=sys.stderr, flush=True)

    def close() -> None:
        if state["bar"] is not None:
            state["bar"].close()

    return update, close


def run_eval(args) -> int:
    from mlnplan.rewards.evaluation import evaluate_protocols, variant_options

    options, features = variant_options(args.variant, args.model)  # errors before any work
    if args.train_on is not None and args.train_on == args.dataset:
        raise DataError(f"--train-on {args.train_on}: the test set itself; leave --train-on out for "
                        "leave-one-out on it")
    update, close = _progress_bar(f"{args.dataset} {args.model}")
    try:
        runs = evaluate_protocols(args.data, args.dataset, args.model, runs=[(args.protocol, args.tie_break)],
                                  train_dataset=args.train_on, weighting=args.weighting, kb=_kb(args.kb),
                                  machine_order=args.machine_order, machine_names=args.machine_names,
                                  limit=args.limit, model_options=options, progress=update, features=features)
    finally:
        close()
    result = next(iter(runs.values()))
    how = "leave-one-out" if args.train_on is None else f"trained on {args.train_on}"
    if args.json:
        print(json.dumps({**result.to_json(), "protocol": args.protocol, "variant": args.variant,
                          "train": args.train_on or args.dataset, "evaluation": how}))
    else:
        variant = "" if args.variant == "paper" else f", {args.variant}"
        print(f"{result.dataset} {result.model} ({how}{variant}): {100 * result.accuracy:.2f}% "
              f"({result.correct}/{result.total}) in {result.seconds:.1f} s")
    return 0


# ---------------------------------------------------------------------------------- train


def _check_output(path: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise DataError(f"{path}: is a folder; give a file name for the model, e.g. {path}/commands.json")
    if not os.path.isdir(folder):
        raise DataError(f"{path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise DataError(f"{path}: cannot write in folder {folder} (permission denied)")


def run_train(args) -> int:
    import time

    from mlnplan.rewards.dataset import DATASETS, load_dataset
    from mlnplan.rewards.evaluation import train_on_instances
    from mlnplan.rewards.grounding import TaskModelCache
    from mlnplan.language.models import save_model

    from mlnplan.rewards.evaluation import variant_options
    from mlnplan.rewards import features as command_features

    _check_output(args.output)  # before training, so a bad path costs no training time
    options, features = variant_options(args.variant, args.model)
    kb = _kb(args.kb)
    start = time.perf_counter()
    spec = DATASETS[args.dataset]
    if kb is None:
        kb = command_features.features_kb(spec.kb) if features else spec.kb
    if features:
        command_features.check_features_kb(kb)
    instances = load_dataset(args.data, args.dataset)
    names = spec.shown if args.machine_names == "shown" else ()
    cache = TaskModelCache(kb=kb, weighting=args.weighting, machine_order=args.machine_order, machine_names=names)
    model = train_on_instances(instances, args.model, cache=cache, model_options=options)
    metadata = {"dataset": args.dataset, "kb": str(kb), "weighting": args.weighting,
                "machine_order": args.machine_order, "machine_names": [list(p) for p in names],
                "instances": len(instances), "variant": args.variant}
    if features:
        relatedness = (options or {}).get("relatedness", "named")
        learned = command_features.learn_preferences(instances, cache, relatedness=relatedness)
        metadata["features"] = command_features.preferences_to_json(learned, relatedness=relatedness)
    save_model(model, args.output, metadata=metadata)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({"model": args.model, "output": args.output, **metadata, "seconds": round(seconds, 3)}))
    else:
        print(f"trained {args.model} on {len(instances)} {args.dataset} instances in {seconds:.1f} s; "
              f"wrote {args.output}")
    return 0


# ---------------------------------------------------------------------------------- ground


def read_state_argument(value: str) -> str:
    """The state line of ``--state``: the value itself, or the first state line of a file."""
    if os.path.isfile(value):
        with open(value, encoding="utf-8") as fh:
            for line in fh:
                line = line.strip()
                if line.startswith(("room,", "door,", "block,", "agent,")):
                    return line
        raise DataError(f"{value}: no state line (space-separated room,/door,/block,/agent, tokens)")
    if "," not in value:
        raise DataError(f"--state {value!r}: neither a file nor a state line")
    return value.strip()


def run_ground(args) -> int:
    from mlnplan.errors import MLNError
    from mlnplan.language.tokenize import tokenize_command
    from mlnplan.rewards.grounding import TaskModelCache, ground_tokens
    from mlnplan.language.models import load_model
    from mlnplan.rewards.planner import plan
    from mlnplan.rewards.world import parse_state

    kb = _kb(args.kb)  # a bad --kb is reported before the model is read
    if args.model is None:
        raise ModelNotTrainedError(
            "no language model given; train one first (the command data cannot be bundled), e.g.\n"
            "    mlnplan train-commands --data ../shared/data --dataset amt-simplified --model ibm2 -o commands.json\n"
            "and pass --model commands.json")
    model, metadata = load_model(args.model)
    tokens = tokenize_command(args.text)
    if not tokens:
        raise DataError("the command is empty")
    line = read_state_argument(args.state)
    state = parse_state(line, colours=args.colours)
    cache = TaskModelCache(kb=kb or metadata.get("kb", "cleanup.mln"),
                           machine_order=metadata.get("machine_order", "original"),
                           machine_names=tuple(tuple(p) for p in metadata.get("machine_names", ())))
    space = cache.space(line, args.colours)
    if metadata.get("features"):  # a command-features model (train-commands --variant features)
        from mlnplan.rewards.features import preferences_from_json, with_command_features

        formulas, relatedness = preferences_from_json(metadata["features"], cache.kb)
        space = with_command_features(space, tokens, formulas, names=cache.machine_names, relatedness=relatedness)
    ranked = ground_tokens(model, tokens, space, grouping="reward")
    best = ranked[0].task
    try:
        actions = list(plan(state, best, action_space=args.action_space))
        reason = None
    except MLNError as exc:
        actions, reason = [], str(exc)
    if args.json:
        print(json.dumps({"tasks": [{"task": t.task, "probability": t.probability} for t in ranked],
                          "plan": actions}))
        return 0
    for t in ranked[: args.top]:
        print(f"{t.probability:8.4f}  {t.task}")
    if len(ranked) > args.top:
        print(f"          ({len(ranked) - args.top} less probable tasks not shown)")
    if reason:
        print(f"no plan: {reason}")
    else:
        print(f"plan ({len(actions)} actions): {', '.join(actions) if actions else '(already satisfied)'}")
    return 0
