"""Regenerate Tables I and II of MacGlashan et al. (RSS 2015) from scratch, beside the paper's.

Every cell is a leave-one-out run of ``mlnplan.rewards.evaluation.evaluate_protocols`` (the same
code as ``mlnplan eval commands``): 5 data sets x 3 models (Task (BoW), Task (IBM2),
Action (IBM2)), each scored under both protocols in one pass: ``paper`` (labels compared as
strings, exact ties broken in the released code's order) and ``merged`` (one reward function per
set of goal atoms, ties at random; the CLI's default). Then the cross-study cells: a model
trained on all of one study grounds every command of the other (expert-MD -> AMT original,
AMT original -> expert-MD). Cells run in parallel processes (``--jobs``, default 2). Writes,
into ``--out``:

* ``commands_tables.md``: both tables, ours (both protocols) beside the paper's, with the
  difference and time, and the cross-study table beside the in-study figures;
* ``commands_results.json``: every cell's JSON (as ``mlnplan eval commands --json`` prints);
* ``commands_accuracy.png``: a bar chart of ours vs the paper's per cell, chance levels dashed.

Run:  .venv/bin/python benchmarks/eval_commands.py --data ../shared/data --out benchmarks/results
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

# The paper's numbers (camera-ready Tables I and II) and chance levels, as reference values.
PAPER = {
    ("amt-simplified", "bow"): 83.75, ("amt-original", "bow"): 53.75, ("amt-novel", "bow"): 51.80,
    ("amt-simplified", "ibm2"): 81.25, ("amt-original", "ibm2"): 74.16, ("amt-novel", "ibm2"): 73.33,
    ("amt-simplified", "action"): 69.58, ("amt-original", "action"): 69.58, ("amt-novel", "action"): 21.94,
    ("expert", "bow"): 48.30, ("expert", "ibm2"): 65.25, ("expert", "action"): 49.15,
    ("expert-md", "bow"): 52.28, ("expert-md", "ibm2"): 79.73, ("expert-md", "action"): 49.67,
}
CHANCE = {"amt-simplified": 37.5, "amt-original": 37.5, "amt-novel": 33.3, "expert": 8.7, "expert-md": 8.6}
MODEL_NAMES = {"bow": "Task (BoW)", "ibm2": "Task (IBM2)", "action": "Action (IBM2)"}
AMT = ("amt-simplified", "amt-original", "amt-novel")
EXPERT = ("expert", "expert-md")
COLUMN = {"amt-simplified": "simplified", "amt-original": "original", "amt-novel": "NE",
          "expert": "expert (118)", "expert-md": "expert-MD (153)"}


#: The cross-study cells: (train data set, test data set).
TRANSFER = (("expert-md", "amt-original"), ("amt-original", "expert-md"))
RUNS = (("paper", None), ("merged", None))
#: Model variants of the cross-study table: the paper's models, and the same with backoffs for
#: what one study never saw of the other (words and machine words never seen: the word a machine
#: word names, ``lexical``; command lengths never seen with a machine length: the smoothed length
#: model). Fixed before any cross-study run; the in-study leave-one-out cell is run with each.
#: *wordnet*: the backoff with WordNet relatedness instead of the named word alone (a word backs
#: off to the machine word(s) it is most related to; ``mlnplan.taxonomy.relatedness``).
VARIANTS = {"paper": {}, "backoff": {"bow": {"lexical": 0.5},
                                     "ibm2": {"lexical": 0.5, "length_estimate": "smoothed"}},
            "wordnet": {"bow": {"lexical": 0.5, "relatedness": "wordnet"},
                        "ibm2": {"lexical": 0.5, "length_estimate": "smoothed", "relatedness": "wordnet"}}}
#: *features*: the *wordnet* model with the command features of ``kb/command_features.mln`` (the
#: room named last, the blocks named), their weights learned on the training commands by the
#: engine (``mlnplan.rewards.features``).
VARIANTS["features"] = VARIANTS["wordnet"]
FEATURES = {"features"}


def run_cell(data: str, dataset: str, model: str, weighting: str, train: str | None = None,
             machine_order: str = "parts", variant: str = "paper") -> dict:
    """One cell under both protocols: ``{protocol: cell json}``."""
    from mlnplan.rewards.evaluation import evaluate_protocols

    options = VARIANTS[variant].get(model) or None
    results = evaluate_protocols(data, dataset, model, runs=RUNS, train_dataset=train, weighting=weighting,
                                 machine_order=machine_order, model_options=options,
                                 features=variant in FEATURES)
    out = {}
    for (protocol, _), r in results.items():
        j = r.to_json()
        j.update(protocol=protocol, ties=r.ties, train=train or dataset, variant=variant)
        out[protocol] = j
    return out


def _cell(results, dataset, model) -> str:
    r = results[(dataset, model)]
    paper_p, merged = r["paper"], r["merged"]
    ours = 100 * paper_p["accuracy"]
    paper = PAPER[(dataset, model)]
    return (f"{ours:.2f} % ({paper_p['correct']}/{paper_p['total']}) | {paper:.2f} % | {ours - paper:+.2f} | "
            f"{100 * merged['accuracy']:.2f} % ({merged['correct']}/{merged['total']})")


def tables(results: dict, transfer: dict, *, total_seconds: float, jobs: int, weighting: str) -> str:
    lines = ["# RSS 2015 Tables I and II, regenerated", "",
             f"Leave-one-out accuracy; ours beside the paper's (difference in points). Training weights: "
             f"`{weighting}`. *paper* protocol: labels compared as strings, exact ties broken in the "
             "released code's order (Java 8 HashMap); *merged* protocol (the default of `mlnplan eval "
             "commands`): one reward function per set of goal atoms, compared as sets, exact ties broken "
             f"at random (seeded per test). Generated by `benchmarks/eval_commands.py` on "
             f"{platform.node() or 'this machine'} ({os.cpu_count()} cores, {jobs} parallel jobs) in "
             f"{total_seconds:.0f} s wall time.", "",
             "## Table I (AMT)", "",
             "| grounding model | data set | ours (paper protocol) | paper | diff | ours (merged) | seconds |",
             "|---|---|---|---|---|---|---|"]
    for model in ("bow", "ibm2", "action"):
        for ds in AMT:
            lines.append(f"| {MODEL_NAMES[model]} | {COLUMN[ds]} | {_cell(results, ds, model)} | "
                         f"{results[(ds, model)]['paper']['seconds']:.1f} |")
    lines += ["", "## Table II (expert)", "",
              "| data set | grounding model | ours (paper protocol) | paper | diff | ours (merged) | seconds |",
              "|---|---|---|---|---|---|---|"]
    for ds in EXPERT:
        for model in ("bow", "ibm2", "action"):
            lines.append(f"| {COLUMN[ds]} | {MODEL_NAMES[model]} | {_cell(results, ds, model)} | "
                         f"{results[(ds, model)]['paper']['seconds']:.1f} |")
    lines += ["", "Chance: " + ", ".join(f"{COLUMN[d]} {c} %" for d, c in CHANCE.items()) + ".", ""]
    if transfer:
        lines += transfer_table(results, transfer)
    return "\n".join(lines)


def transfer_table(results: dict, transfer: dict) -> list[str]:
    """The cross-study table (markdown lines): each transfer cell beside the in-study figure."""
    lines = ["## Cross-study transfer", "",
             "Trained on all of one study, tested on every command of the other (its own start "
             "state, knowledge base and machine language: the colour and shape names its "
             "participants saw), merged protocol; beside it the in-study leave-one-out figure of "
             "the test set with the same model (merged protocol). *paper*: the paper's models; "
             "*backoff*: the same with backoffs for what the training study never saw (the word a "
             "machine word names, the smoothed length model); *wordnet*: the backoff with WordNet "
             "relatedness (a word backs off to the machine words it is most related to); *features*: "
             "*wordnet* with the command features (the room named last, the blocks named) whose "
             "weights the engine learns on the training study.", "",
             "| trained on | tested on | grounding model | model | transfer | in-study LOO | diff | seconds |",
             "|---|---|---|---|---|---|---|---|"]
    for (train, test, model, variant), r in sorted(transfer.items()):
        t = r["merged"]
        loo = (results.get((test, model), {}) if variant == "paper"
               else transfer.get((test, test, model, variant), {})).get("merged")
        if train == test:
            continue
        loo_text = f"{100 * loo['accuracy']:.2f} %" if loo else "-"
        diff = f"{100 * (t['accuracy'] - loo['accuracy']):+.2f}" if loo else "-"
        lines.append(f"| {COLUMN[train]} | {COLUMN[test]} | {MODEL_NAMES[model]} | {variant} | "
                     f"{100 * t['accuracy']:.2f} % ({t['correct']}/{t['total']}) | {loo_text} | {diff} | "
                     f"{t['seconds']:.1f} |")
    lines.append("")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default="../shared/data", help="the commandsToTasks folder or its parent")
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--weighting", default="posterior", choices=("posterior", "original"))
    ap.add_argument("--datasets", default=",".join(AMT + EXPERT))
    ap.add_argument("--models", default="bow,ibm2,action")
    ap.add_argument("--machine-order", default="parts", choices=("parts", "original", "task"),
                    help="how machine strings list the binding constraints (docs/rewards-eval.md)")
    ap.add_argument("--no-transfer", dest="transfer", action="store_false",
                    help="skip the cross-study cells")
    ap.add_argument("--transfer-only", action="store_true",
                    help="run only the cross-study cells and the in-study cells of --in-study")
    ap.add_argument("--in-study", default="backoff,wordnet",
                    help="variants whose in-study leave-one-out cell of each test set is run beside the "
                         "cross-study cells (default backoff,wordnet; 'features' learns its weights in every "
                         "fold, about 10 s each; 'paper' only matters with --transfer-only, the 15 cells "
                         "hold it otherwise)")
    args = ap.parse_args(argv)

    from mlnplan.rewards.dataset import resolve_data_root

    try:
        resolve_data_root(args.data)
    except Exception as exc:  # a readable message, not a traceback, when the data is absent
        print(f"eval_commands: {exc}", file=sys.stderr)
        return 2
    cells = [] if args.transfer_only else \
        [(d, m, None, "paper") for d in args.datasets.split(",") for m in args.models.split(",")]
    if args.transfer or args.transfer_only:
        models = [m for m in ("ibm2", "bow") if m in args.models.split(",")]
        cells += [(test, m, train, v) for train, test in TRANSFER for m in models for v in VARIANTS]
        # the in-study figure of each test set with the variant models (the paper model's is above)
        in_study = [v for v in args.in_study.split(",") if v]
        unknown = sorted(set(in_study) - set(VARIANTS))
        if unknown:
            ap.error(f"--in-study: unknown variant(s) {', '.join(unknown)}; known: {', '.join(VARIANTS)}")
        cells += [(test, m, test, v) for _, test in TRANSFER for m in models for v in in_study if v != "paper"]
        if args.transfer_only and "paper" in in_study:  # the paper model's in-study cells of the test sets
            cells += [(test, m, None, "paper") for _, test in TRANSFER for m in models]
    # Longest cells first so the two workers finish together.
    order = {"ibm2": 0, "action": 1, "bow": 2}
    cells.sort(key=lambda c: (c[2] not in (None, c[0]), order.get(c[1], 3), c[0] != "amt-novel"))
    start = time.perf_counter()
    results, transfer = {}, {}
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {pool.submit(run_cell, args.data, d, m, args.weighting, None if t == d else t,
                               args.machine_order, v): (d, m, t, v)
                   for d, m, t, v in cells}
        for fut in as_completed(futures):
            d, m, t, v = futures[fut]
            r = fut.result()
            if t is None:
                results[(d, m)] = r
            else:
                transfer[(t, d, m, v)] = r
            p, g = r["paper"], r["merged"]
            print(f"{(t + ' -> ' if t else '') + d:30s} {m:6s} {v:7s} paper {100 * p['accuracy']:6.2f} % "
                  f"merged {100 * g['accuracy']:6.2f} % (paper's {PAPER.get((d, m), float('nan')):.2f}) "
                  f"{p['seconds']:6.1f} s", file=sys.stderr, flush=True)
    total = time.perf_counter() - start
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from mlnplan.fileio import write_text_atomically  # a run stopped midway leaves the old files whole

    write_text_atomically(out / "commands_results.json", json.dumps(
        {"weighting": args.weighting, "seconds": round(total, 1),
         "cells": [results[c][p] for c in sorted(results) for p in ("paper", "merged")],
         "transfer": [transfer[c][p] for c in sorted(transfer) for p in ("paper", "merged")]}, indent=1) + "\n")
    if all((d, m) in results for d in AMT + EXPERT for m in ("bow", "ibm2", "action")):
        write_text_atomically(out / "commands_tables.md", tables(results, transfer, total_seconds=total,
                                                                 jobs=args.jobs, weighting=args.weighting))
        from mlnplan.plot import bar_chart

        cats = [f"{COLUMN[d]}\n{MODEL_NAMES[m]}" for d in AMT + EXPERT for m in ("bow", "ibm2", "action")]
        bar_chart(cats, {"mlnplan (paper protocol)": [results[(d, m)]["paper"]["accuracy"] for d in AMT + EXPERT
                                                      for m in ("bow", "ibm2", "action")],
                         "mlnplan (merged)": [results[(d, m)]["merged"]["accuracy"] for d in AMT + EXPERT
                                              for m in ("bow", "ibm2", "action")],
                         "paper": [PAPER[(d, m)] / 100 for d in AMT + EXPERT for m in ("bow", "ibm2", "action")]},
                  path=out / "commands_accuracy.png", title="RSS 2015 Tables I and II: leave-one-out accuracy",
                  reference={c: CHANCE[d] / 100 for c, (d, _) in
                             zip(cats, [(d, m) for d in AMT + EXPERT for m in ("bow", "ibm2", "action")])})
    elif transfer:
        write_text_atomically(out / "commands_transfer.md", "\n".join(transfer_table(results, transfer)) + "\n")
    print(f"total {total:.0f} s; wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
