"""``mlnplan repl``: the dialogue with the robot (``make repl``).

::

    mlnplan repl [--world WORLD.json] [--kb LEARNED.sheets] [--sheets MORE.sheets]...

On a terminal: a prompt with history and completion (prompt_toolkit); otherwise plain lines,
so ``mlnplan repl < script.txt`` runs a scripted dialogue and prints the transcript. What the
dialogue learns is kept in LEARNED.sheets (default ``$XDG_DATA_HOME/mlnplan/learned.sheets``)
and loaded again at the next start. See ``docs/dialogue.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

VERBS = ("repl",)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "repl", help="talk to the robot: instructions, facts, questions; it asks what it lacks",
        description="The dialogue: give instructions, state facts, ask questions; when the "
        "robot lacks a procedure it asks, learns the answer and keeps it in LEARNED.sheets.")
    p.add_argument("--world", metavar="WORLD.json",
                   help="the workspace (default: the built-in kitchen with breakfast things, "
                   "kb/dialogue_kitchen.json)")
    p.add_argument("--kb", metavar="LEARNED.sheets",
                   help="the knowledge file for what the dialogue learns (default: "
                   "$XDG_DATA_HOME/mlnplan/learned.sheets, ~/.local/share/... without it)")
    p.add_argument("--sheets", action="append", default=[], metavar="SHEETS",
                   help="more instruction sheets to know, read only (a .sheets file or "
                   "folder; repeatable)")
    p.set_defaults(run=run_repl)


def run_repl(args) -> int:
    from mlnplan.dialogue.console import Console
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.dialogue.store import KnowledgeStore
    from mlnplan.plans.knowledge import default_kb, load_kb
    from mlnplan.plans.world import check_types, load_world

    store = KnowledgeStore(args.kb)
    learned = store.load()
    world = load_world(args.world) if args.world else None
    kb = load_kb(args.sheets) if args.sheets else default_kb()
    for p in args.sheets:
        if not Path(p).exists():
            raise FileNotFoundError(2, "no such file", p)
    dialogue = Dialogue(world, kb, learned=learned, store=str(store.path))
    check_types(dialogue.state.world, dialogue.tx)
    interactive = sys.stdin.isatty() and sys.stdout.isatty()
    return Console(dialogue, store).run(interactive=interactive)
