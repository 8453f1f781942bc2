"""Turn latency of the dialogue (issue 12: "each turn answers in under 2 s on this machine").

Each transcript of ``examples/dialogue/`` is replayed in-process on a fresh
:class:`~mlnplan.dialogue.manager.Dialogue` after its warm-up (what ``mlnplan repl`` does in a
background thread while the first line is typed), ``--repeat`` times; a turn's figure is its
best (and worst) wall time over the repetitions. The warm-up itself, and the turns of a fresh
``mlnplan repl`` process fed breakfast.txt at once or with a person's pauses, are timed too. The machine's load average is written
beside the figures: on a shared 2-core machine they vary with it.

Run:  .venv/bin/python benchmarks/dialogue.py [--repeat 3] [--out benchmarks/results]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
EX = ROOT / "examples" / "dialogue"
SCRIPTS = ("breakfast", "clear_table", "milkshake")
#: Besides the transcripts: answers of steps to "How do I ...?" in the default workspace (the
#: answer's sentences are read by the plan model one by one; part A's exact inference grows
#: with the senses of their nouns).
TAUGHT = (("make tea", "Boil water. Put the tea bag into the cup."),
          ("make coffee", "Boil water. Pour the water into the cup."))


def _script(name):
    lines = (EX / f"{name}.txt").read_text(encoding="utf-8").splitlines()
    run = next(l for l in lines if l.startswith("# Run:"))
    world = re.search(r"--world (\S+)", run)
    world = world.group(1) if world else None  # the default workspace, as `make repl`
    sheets = re.findall(r"--sheets (\S+)", run)
    return world, sheets, [l for l in lines if l.strip() and not l.startswith("#")]


def _dialogue(world, sheets, learned=()):
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.plans import load_kb, load_world

    kb = load_kb([ROOT / s for s in sheets]) if sheets else None
    return Dialogue(load_world(ROOT / world) if world else None, kb, learned=learned)


def rows(repeat: int = 3):
    """``(script, turn, best s, worst s)`` for every turn, and the warm-up seconds."""
    t0 = time.perf_counter()
    d = _dialogue(None, [])
    d.warm_up()
    warm = time.perf_counter() - t0
    out = []
    for name in SCRIPTS:
        world, sheets, lines = _script(name)
        times = [[] for _ in lines]
        learned = ()
        for _ in range(repeat):
            d = _dialogue(world, sheets)
            for k, line in enumerate(lines):
                t = time.perf_counter()
                d.turn(line)
                times[k].append(time.perf_counter() - t)
            learned = d.state.learned
        out += [(name, line, min(ts), max(ts)) for line, ts in zip(lines, times)]
        if name == "breakfast":  # a restart that loads what breakfast.txt taught
            _, _, again = _script("breakfast_again")
            ts = []
            for _ in range(repeat):
                d = _dialogue(world, sheets, learned)
                t = time.perf_counter()
                d.turn(again[0])
                ts.append(time.perf_counter() - t)
            out.append(("breakfast_again", again[0] + " (after a restart)", min(ts), max(ts)))
    for task, answer in TAUGHT:
        asked, taught = [], []
        for _ in range(repeat):
            d = _dialogue(None, [])
            t = time.perf_counter()
            d.turn(task)
            asked.append(time.perf_counter() - t)
            t = time.perf_counter()
            d.turn(answer)
            taught.append(time.perf_counter() - t)
        out += [("steps answer", task, min(asked), max(asked)),
                ("steps answer", answer, min(taught), max(taught))]
    return out, warm


def cold_session(pause: float) -> list[float]:
    """A fresh ``mlnplan repl`` process with no options (as ``make repl``), fed the lines of
    breakfast.txt one at a time: ``pause`` seconds after the start and after each answer (a
    person reading and typing; 0 for a script), then the line. Returns, per line, the wall
    seconds from writing it to the first line of the answer."""
    _, _, lines = _script("breakfast")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, XDG_DATA_HOME=tmp)
        proc = subprocess.Popen([sys.executable, "-m", "mlnplan", "repl"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, text=True, cwd=ROOT, env=env, bufsize=1)
        out = []
        for line in lines:
            time.sleep(pause)
            t = time.perf_counter()
            proc.stdin.write(line + "\n")
            proc.stdin.flush()
            for got in proc.stdout:
                if got.startswith("robot:"):
                    out.append(time.perf_counter() - t)
                    break
        proc.stdin.close()
        proc.stdout.read()
        if proc.wait() != 0:
            raise SystemExit(f"mlnplan repl failed with status {proc.returncode}")
        return out


def bench(results_dir: Path, *, repeat: int = 3) -> Path:
    load0 = os.getloadavg()[0]
    table, warm = rows(repeat)
    sessions = {pause: cold_session(pause) for pause in (0.0, 5.0)}
    load1 = os.getloadavg()[0]
    lines = ["# Dialogue turn latency", "",
             f"`benchmarks/dialogue.py --repeat {repeat}`, in-process, after the warm-up; "
             f"{os.cpu_count()} cores, load average {load0:.1f} before and {load1:.1f} after "
             "(a shared machine: figures vary with the load).", "",
             "| transcript | turn | best s | worst s |", "|---|---|---:|---:|"]
    for name, line, best, worst in table:
        shown = line if len(line) < 60 else line[:57] + "..."
        lines.append(f"| {name} | {shown} | {best:.3f} | {worst:.3f} |")
    slowest = max(t[3] for t in table)
    lines += ["", f"Slowest turn after the warm-up (worst of {repeat}): {slowest:.3f} s; the "
              f"2 s target {'is met' if slowest < 2 else 'is NOT met'} for every turn once the "
              "warm-up is done.",
              f"Warm-up (WordNet index, grammars, plan model, the sheets' parses for role "
              f"labelling; run in steps between turns while lines are typed): {warm:.2f} s.",
              "", "A fresh `mlnplan repl` process with no options (the default workspace, as "
              "`make repl`), fed the lines of breakfast.txt one at a time; seconds from a line "
              "to its answer, with the line sent at once (a script) or 5 s after the start "
              "and after each answer (a person reading and typing):", "",
              "| turn | " + " | ".join(f"pause {p:.0f} s" for p in sessions) + " |",
              "|---|" + "---:|" * len(sessions)]
    _, _, script = _script("breakfast")
    for k, line in enumerate(script):
        lines.append(f"| {line} | " + " | ".join(f"{ts[k]:.3f}" for ts in sessions.values())
                     + " |")
    lines += [""]
    results_dir.mkdir(parents=True, exist_ok=True)
    path = results_dir / "dialogue.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    path = bench(args.out, repeat=args.repeat)
    print(path.read_text(encoding="utf-8"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
