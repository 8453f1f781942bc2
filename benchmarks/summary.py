"""``make bench``'s summary: one Markdown table and one plot (issue 9.9).

``benchmarks/results/summary.md`` holds a single table with

* every sampler's largest error against exact inference on every golden model, at default
  settings (``benchmarks/samplers.py``: ``error_rows``; the largest over its seeds);
* smokers against the number of people, each task in its own process per engine on the same
  generated files (``benchmarks/peer_pracmln.py``: ``write_smokers``), side by side on this
  machine in one run: grounding and exact MAP against pracmln 1.2.4 (``.venv-peer``), marginals
  against ProbLog 2 on the smokers written as ProbLog (``.venv-problog``; a different model, so
  only the times compare), and lifted inference against its peer when ``benchmarks/lifted.py``
  provides ``peer_rows``. Every peer cell is a ratio: peer seconds / mlnplan seconds (> 1:
  mlnplan is faster) and peer / mlnplan peak memory of the task process;

and ``summary.png`` (matplotlib, Agg) plots seconds and peak memory against the number of
people for every engine and task. A peer whose venv is absent is skipped with the command that
makes it; the other columns are still measured.

Run:  .venv/bin/python benchmarks/summary.py [--sizes 2,5,10,20,50,100,200,500,1000] [--quick]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import re
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PEERS = HERE / "peers"
PROBLOG_VENV = Path(os.environ.get("PROBLOG_VENV", ROOT / ".venv-problog"))
SIZES = (2, 5, 10, 20, 50, 100, 200, 500, 1000)
PRACMLN_MAX = {"ground": 200, "map": 100}  # pracmln takes minutes beyond (peer_pracmln.md)


def _load(name):
    path = HERE / f"{name}.py"
    if not path.exists():
        return None
    spec = importlib.util.spec_from_file_location(f"benchmarks_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def sampler_rows(samplers, seeds):
    """(model, method, largest error over the seeds, largest seconds)."""
    worst = {}
    for r in samplers.error_rows(seeds=seeds):
        key = (r["model"], r["method"])
        err, secs = worst.get(key, (0.0, 0.0))
        worst[key] = (max(err, r["max_error"]), max(secs, r["seconds"]))
    return [(m, meth, e, s) for (m, meth), (e, s) in worst.items()]


def _friends(evidence):
    return [tuple(k[len("Friends("):-1].split(",")) for k, v in evidence.items()
            if k.startswith("Friends(") and v]


def smokers_rows(pp, sizes, *, limit, log, marginal_method):
    """Per size and task: mlnplan's and each peer's driver output (seconds, peak memory)."""
    have_pracmln = pp.PEER_PY.exists()
    problog_py = PROBLOG_VENV / "bin" / "python"
    have_problog = problog_py.exists()
    if not have_pracmln:
        log(f"skip pracmln column: no {pp.PEER_PY} (make peer-setup)")
    if not have_problog:
        log(f"skip ProbLog column: no {problog_py} (bash benchmarks/peers/setup_problog.sh)")
    peer_env = dict(os.environ, XDG_DATA_HOME=str(pp.PEER_VENV / "share"))
    gave_up = set()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        src, commit = pp.snapshot(Path(tmp) / "head")
        mine_env = dict(os.environ, PYTHONPATH=str(src)) if src else None
        log(f"mlnplan from the {'commit ' + commit if commit else 'working tree'}")
        for n in sizes:
            mln, db, people, evidence = pp.write_smokers(Path(tmp), n)
            base = {"mln": mln, "db": db, "queries": ["Smokes", "Cancer"], "cw": True}
            tasks = {"ground": dict(base, task="ground"),
                     "map": dict(base, task="map", method="wcsp"),
                     "marginals": dict(base, task="marginal", method=marginal_method, seed=0)}
            for task, spec in tasks.items():
                repeat = 3 if n <= 100 else 1
                mine = pp.run_driver(pp.MLNPLAN_PY, PEERS / "mlnplan_driver.py", spec,
                                     limit=limit, repeat=repeat, env=mine_env)
                row = {"n": n, "task": task, "mlnplan": mine, "peers": {}}
                if task in ("ground", "map") and have_pracmln and n <= PRACMLN_MAX[task] \
                        and ("pracmln", task) not in gave_up:
                    peer = pp.run_driver(pp.PEER_PY, PEERS / "pracmln_driver.py",
                                         dict(spec, peer_method="wcsp"), limit=limit,
                                         repeat=repeat, env=peer_env)
                    row["peers"]["pracmln"] = peer
                    if peer.get("seconds") is None:
                        gave_up.add(("pracmln", task))
                if task == "marginals" and have_problog and ("problog", task) not in gave_up:
                    spec_p = {"persons": people, "friends": _friends(evidence),
                              "smokes": {k[len("Smokes("):-1]: v for k, v in evidence.items()
                                         if k.startswith("Smokes(")}}
                    peer = pp.run_driver(problog_py, PEERS / "problog_driver.py", spec_p,
                                         limit=limit, repeat=repeat)
                    row["peers"]["problog"] = peer
                    if peer.get("seconds") is None:
                        gave_up.add(("problog", task))
                rows.append(row)
                log(f"n={n} {task}: mlnplan {_secs(mine)}" + "".join(
                    f", {k} {_secs(v)}" for k, v in row["peers"].items()))
    return rows, commit


def lifted_rows(lifted, log, *, results_dir=None):
    """Lifted inference's rows: its time against domain size (classic smokers, 10^4 and beyond)
    and ln Z against the WFOMC peer as ratios.

    ``make bench`` runs ``benchmarks/lifted.py`` before this summary, so its ``lifted.md`` in
    ``results_dir`` is read when it is there (the peer takes minutes: it is not run twice);
    otherwise the scaling rows (n = 10^4, 10^5) are measured here and the peer rows by
    ``lifted.peer_rows``.
    """
    md = Path(results_dir) / "lifted.md" if results_dir is not None else None
    if md is not None and md.exists():
        rows = lifted_rows_from_markdown(md.read_text(encoding="utf-8"))
        if rows:
            log(f"lifted rows from {md}")
            return rows
    if lifted is None or not hasattr(lifted, "peer_rows"):
        log("skip lifted column: benchmarks/lifted.py (with peer_rows) is not on this branch")
        return []
    out = []
    try:
        out += [{"kind": "scaling", "n": r["n"], "lifted_s": r["lifted_s"],
                 "lifted_cpu_s": r.get("lifted_cpu_s"), "peak_rss_mib": r.get("peak_rss_mib"),
                 "answers": r["answers"]}
                for r in lifted.lifted_scaling(
                     sizes=(10_000, 100_000), repeat=3)]
        out += [{"kind": "peer", **r} for r in lifted.peer_rows()]
    except Exception as exc:  # noqa: BLE001 - a missing peer venv must not stop the summary
        log(f"skip lifted column: {type(exc).__name__}: {exc}")
    return out


def _table(text: str, heading: str) -> list[dict]:
    """The rows of the Markdown table under the ``## heading`` line, as {column: cell}."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("## " + heading)), None)
    if start is None:
        return []
    body = []
    for line in lines[start + 1:]:
        if line.startswith("## "):
            break
        if line.startswith("|"):
            body.append([c.strip() for c in line.strip().strip("|").split("|")])
    if len(body) < 2:
        return []
    return [dict(zip(body[0], cells)) for cells in body[2:]]


def _number(cell):
    try:
        return float(str(cell).rstrip("x").replace(",", ""))
    except ValueError:
        return None


def lifted_rows_from_markdown(text: str) -> list[dict]:
    """The rows of :func:`lifted_rows` read back from ``benchmarks/lifted.py``'s ``lifted.md``."""
    rows = []
    for r in _table(text, "Lifted vs domain size"):
        if _number(r.get("n", "")) is not None and _number(r.get("lifted s", "")) is not None:
            row = {"kind": "scaling", "n": int(_number(r["n"])),
                   "answers": int(_number(r["answers"])), "lifted_s": _number(r["lifted s"])}
            if _number(r.get("CPU s", "")) is not None:
                row["lifted_cpu_s"] = _number(r["CPU s"])
            if _number(r.get("peak RSS MiB", "")) is not None:
                row["peak_rss_mib"] = _number(r["peak RSS MiB"])
            rows.append(row)
    m = re.search(r"Whole command line, n = (\d+) .*?\*\*([0-9.]+) s\*\* — `([^`]+)`", text)
    if m:
        rows.append({"kind": "cli", "n": int(m.group(1)), "wall_s": float(m.group(2)),
                     "command": m.group(3)})
    for r in _table(text, "Lifted vs the WFOMC peer"):
        if _number(r.get("n", "")) is None:
            continue
        peer_s = _number(r.get("peer s", ""))
        row = {"kind": "peer", "model": r["model"], "n": int(_number(r["n"])),
               "lifted_s": _number(r["lifted s"]), "peer_s": peer_s}
        if peer_s is None:
            row["note"] = r.get("relative difference of ln Z", "no answer")
        else:
            row["ratio"] = _number(r["peer / lifted"])
            row["rel_diff"] = _number(r["relative difference of ln Z"])
        rows.append(row)
    return rows


def _secs(out):
    if out.get("seconds") is None:
        return "no answer" if out.get("timed_out") else f"error ({out.get('error', '?')})"
    return f"{out['seconds']:.3f} s"


def _ratio(mine, peer):
    if peer is None:
        return "—"
    if peer.get("seconds") is None:
        if peer.get("timed_out") and mine.get("seconds"):
            return f"> {peer['limit'] / mine['seconds']:.0f}× (no answer in {peer['limit']:.0f} s)"
        return "error"
    if not mine.get("seconds"):
        return "mlnplan: no answer"
    t = peer["seconds"] / mine["seconds"]
    text = f"{t:.1f}×" if t >= 1 else f"{t:.2f}×"
    if peer.get("max_rss_mib") and mine.get("max_rss_mib"):
        text += f", memory {peer['max_rss_mib'] / mine['max_rss_mib']:.1f}×"
    return text


def render(samplers_, smokers, lifted, *, commit, sizes) -> str:
    lines = [
        "# Benchmark summary",
        "",
        f"Written by `make bench` (`benchmarks/summary.py`) on {platform.machine()}, 2 cores "
        f"shared with other work, Python {platform.python_version()}; mlnplan at "
        f"{('commit ' + commit) if commit else 'the working tree'}. Peer cells are ratios: peer "
        "seconds / mlnplan seconds (> 1: mlnplan faster), and peer / mlnplan peak memory of the "
        "task process; each task runs in its own process per engine, best of 3 (1 above 100 "
        "people, so those rows include one-time costs such as building the parser: the kink at "
        "200 in the plot). Details: `benchmarks/results/peer_pracmln.md`, `samplers.md`, `context.md`, "
        "`lifted.md`; plot: `summary.png`.",
        "",
        "| benchmark | case | mlnplan | vs pracmln 1.2.4 | vs ProbLog 2 | vs lifted peer |",
        "|---|---|---|---|---|---|",
    ]
    for model, method, err, _secs_ in samplers_:
        mark = "within 0.02" if err <= 0.02 else "**over 0.02**"
        lines.append(f"| sampler error vs exact | {model} | {method}: {err:.3f} ({mark}) "
                     "| — | — | — |")
    names = {"ground": "smokers: ground", "map": "smokers: exact MAP (wcsp vs WCSP)",
             "marginals": "smokers: marginals"}
    for r in smokers:
        mine = r["mlnplan"]
        state = "ok" if mine.get("seconds") is not None else _secs(mine)
        lines.append(f"| {names[r['task']]} | {r['n']} people | {state} | "
                     f"{_ratio(mine, r['peers'].get('pracmln'))} | "
                     f"{_ratio(mine, r['peers'].get('problog'))} | — |")
    for r in lifted:  # lifted_rows: lifted alone against n, and ln Z against the WFOMC peer
        if "skipped" in r:
            lines.append(f"| lifted: ln Z | — | — | — | — | skipped: {r['skipped']} |")
        elif r.get("kind") == "scaling":
            cpu = f", CPU {r['lifted_cpu_s']:.3f} s" if r.get("lifted_cpu_s") is not None else ""
            if r.get("peak_rss_mib") is not None:
                cpu += f", peak RSS {r['peak_rss_mib']:.0f} MiB"
            lines.append(f"| lifted: marginals, classic smokers | {r['n']:,} people | "
                         f"{r['lifted_s']:.3f} s{cpu} ({r['answers']:,} answers) | — | — | — |")
        elif r.get("kind") == "cli":
            lines.append(f"| lifted: whole command line | {r['n']:,} people | "
                         f"{r['wall_s']:.2f} s (`{r['command']}`) | — | — | — |")
        elif r.get("ratio") is None:
            lines.append(f"| lifted: ln Z, {r['model']} | {r['n']} people | "
                         f"{r['lifted_s']:.4f} s | — | — | {r.get('note', 'no answer')} |")
        else:
            ratio = r["ratio"]
            peer = (f"{ratio:.0f}×" if ratio >= 10 else f"{ratio:.1f}×" if ratio >= 1 else
                    f"{ratio:.2f}×") + f" (ln Z rel. diff {r['rel_diff']:.0e})"
            lines.append(f"| lifted: ln Z, {r['model']} | {r['n']} people | "
                         f"{r['lifted_s']:.4f} s | — | — | {peer} |")
    lines += [
        "",
        "Tasks: ground = parse + ground (`mlnplan.ground` vs pracmln `materialize` + `ground`); "
        "exact MAP = `method=\"wcsp\"` (toulbar2 in-process) vs pracmln `WCSPInference` "
        "(toulbar2 binary); marginals = mlnplan's default sampler on the MLN smokers vs ProbLog "
        "2's exact inference on the ProbLog smokers (stress/influences/cancer, same people, "
        "friends and Smokes evidence; a different model, so only the times compare). A peer "
        "that gave no answer within the limit is not run at larger sizes. pracmln is run up to "
        f"{PRACMLN_MAX['ground']} people for grounding and {PRACMLN_MAX['map']} for MAP. "
        "Lifted rows (`benchmarks/lifted.py`, read from its `lifted.md`: `make bench` writes "
        "it just before this summary; `--lifted-only` takes whatever it holds): `method=\"lifted\"` alone on the classic smokers "
        "(`1.5 Smokes(x) => Cancer(x)`, `1.1 Friends(x,y) => (Smokes(x) <=> Smokes(y))`, every "
        "`Smokes` and `Cancer` marginal and `Friends(P0,P1)`, best of 3; no peer counts this "
        "model), and ln Z of two FO² smokers models against the published WFOMC counter "
        "(`yuanhong-wang/WFOMC`, `fastv2`; ratio = its seconds / lifted's, one peer run).",
        "",
        "Reproduce: `make peer-setup` and `bash benchmarks/peers/setup_wfomc.sh` once, then "
        f"`make bench` (or `.venv/bin/python benchmarks/summary.py --sizes "
        f"{','.join(map(str, sizes))}`).",
        "",
    ]
    return "\n".join(lines)


def plot(smokers, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(11, 4.2))
    series = {}
    for r in smokers:
        for engine, out in [("mlnplan", r["mlnplan"]), *r["peers"].items()]:
            if out.get("seconds") is not None:
                series.setdefault((engine, r["task"]), []).append(
                    (r["n"], out["seconds"], out.get("max_rss_mib")))
    styles = {"mlnplan": "-", "pracmln": "--", "problog": ":"}
    for (engine, task), pts in sorted(series.items()):
        ns = [p[0] for p in pts]
        ax_t.plot(ns, [p[1] for p in pts], styles.get(engine, "-"), marker="o",
                  label=f"{engine} {task}")
        mem = [(p[0], p[2]) for p in pts if p[2]]
        if mem:
            ax_m.plot([m[0] for m in mem], [m[1] for m in mem], styles.get(engine, "-"),
                      marker="o", label=f"{engine} {task}")
    for ax, ylabel in ((ax_t, "seconds (best run)"), (ax_m, "peak memory of the process, MiB")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("people (smokers)")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=7)
    fig.suptitle("smokers: mlnplan and its peers on one machine")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def bench(results_dir: Path, *, sizes=SIZES, seeds=range(3), limit=120.0, log=print) -> Path:
    """Measure and write ``summary.md`` and ``summary.png`` into ``results_dir``."""
    results_dir = Path(results_dir)
    results_dir.mkdir(parents=True, exist_ok=True)
    pp = _load("peer_pracmln")
    samplers = _load("samplers")
    srows = sampler_rows(samplers, seeds) if samplers is not None else []
    from mlnplan.inference import MARGINAL_METHODS

    marginal = "gibbs" if "gibbs" in MARGINAL_METHODS else "mcsat"
    smokers, commit = smokers_rows(pp, sizes, limit=limit, log=log, marginal_method=marginal)
    lifted = lifted_rows(_load("lifted"), log, results_dir=results_dir)
    out = results_dir / "summary.md"
    out.write_text(render(srows, smokers, lifted, commit=commit, sizes=sizes), encoding="utf-8")
    plot(smokers, results_dir / "summary.png")
    import json

    (results_dir / "summary.json").write_text(json.dumps(
        {"samplers": srows, "smokers": smokers, "lifted": lifted, "commit": commit}, indent=1,
        default=str))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--limit", type=float, default=120.0, help="seconds per run")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--lifted-only", action="store_true",
                    help="take the lifted rows again (from OUT/lifted.md, else measured) and "
                         "rewrite the summary from summary.json (the other rows as before)")
    args = ap.parse_args(argv)
    sizes = tuple(int(s) for s in args.sizes.split(",") if s.strip())
    if args.lifted_only:
        import json

        data = json.loads((args.out / "summary.json").read_text())
        data["lifted"] = lifted_rows(_load("lifted"), lambda m: print(m, file=sys.stderr),
                                     results_dir=args.out)
        (args.out / "summary.json").write_text(json.dumps(data, indent=1, default=str))
        out = args.out / "summary.md"
        out.write_text(render(data["samplers"], data["smokers"], data["lifted"],
                              commit=data.get("commit"), sizes=sizes), encoding="utf-8")
        print(out.read_text(encoding="utf-8"))
        return 0
    path = bench(args.out, sizes=sizes, seeds=range(args.seeds), limit=args.limit,
                 log=lambda m: print(m, file=sys.stderr))
    print(path.read_text(encoding="utf-8"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
