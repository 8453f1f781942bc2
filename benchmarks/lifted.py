"""Lifted exact inference against ground exact enumeration and the published WFOMC counter.

Three comparisons on the same machine, in one run:

1. **lifted vs ground exact**, the classic smokers (``1.5 Smokes(x) => Cancer(x)``,
   ``1.1 Friends(x,y) => (Smokes(x) <=> Smokes(y))``, no evidence): every marginal of
   ``Smokes``, ``Cancer`` and ``Friends``, from ``n = 2`` (where enumeration still runs) up;
   the largest difference between the two is reported.
2. **lifted alone vs domain size**: the same model, marginals of ``Smokes``, ``Cancer`` (every
   atom) and ``Friends(P0,P1)``, up to ``n = 10^6``; and the whole command line
   (``mlnplan query FILE.mln -q Smokes,Cancer --method lifted --json``, process start and the
   parse of a 10^4-constant domain included).
3. **lifted vs the peer** (``yuanhong-wang/WFOMC``, ``fastv2``, in ``.venv-wfomc`` made by
   ``benchmarks/peers/setup_wfomc.sh``): ``ln Z`` of two smokers models in the peer's own syntax
   — the issue's ``2 Fr(x,y) ^ Sm(x) => Sm(y)`` and the peer repository's
   ``models/friends-smokes.mln`` (``!Fr(x,x).``, ``Fr(x,y) => Fr(y,x).``,
   ``2.7 Fr(x,y) ^ Sm(x) => Sm(y)``). (The classic model crashes the peer: ``S(x) <=> S(y)`` on
   the diagonal simplifies to ``True`` and its symbol table has no entry for it.) Times are the
   count alone on both sides (the peer's parse and import apart), best of ``repeat``.

Run::

    .venv/bin/python benchmarks/lifted.py [--out benchmarks/results] [--quick]
    .venv/bin/python benchmarks/lifted.py --only scaling|cli [--sizes 10000,100000]

``rows(...)`` returns the measured rows; ``bench(results_dir)`` (``make bench``) writes
``lifted.md``. Without ``.venv-wfomc`` the peer rows say so and are skipped.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

import mlnplan  # noqa: E402
from mlnplan.inference import query  # noqa: E402
from mlnplan.inference.lifted import log_partition  # noqa: E402

PEER_PY = Path(os.environ.get("WFOMC_VENV", ROOT / ".venv-wfomc")) / "bin" / "python"
MLNPLAN_PY = Path(os.environ.get("MLNPLAN_PYTHON", ROOT / ".venv" / "bin" / "python"))
OUT_NAME = "lifted.md"

CLASSIC = ("Smokes(person)\nCancer(person)\nFriends(person, person)\n"
           "1.5 Smokes(x) => Cancer(x)\n1.1 Friends(x, y) => (Smokes(x) <=> Smokes(y))\n")
PEER_MODELS = {
    "2 Fr(x,y) ^ Sm(x) => Sm(y)": (
        "Sm(person)\nFr(person, person)\n2 Fr(x, y) ^ Sm(x) => Sm(y)\n",
        "2 fr(X,Y) & sm(X) -> sm(Y)\n"),
    "friends-smokes.mln (peer's)": (
        "Sm(person)\nFr(person, person)\n!Fr(x, x).\nFr(x, y) => Fr(y, x).\n"
        "2.7 Fr(x, y) ^ Sm(x) => Sm(y)\n",
        "~fr(X,X).\nfr(X,Y) -> fr(Y,X).\n2.7 fr(X,Y) & sm(X) -> sm(Y)\n"),
}


def _with_domain(text: str, n: int):
    """The model with ``person = {P0, ..., P(n-1)}`` (set on the parsed MLN: parsing a
    million-constant line is the parser's benchmark, not this one's)."""
    mln = mlnplan.parse_mln(text)
    return dataclasses.replace(mln, domains=(("person", tuple(f"P{i}" for i in range(n))),))


def _best(fn, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def ground_vs_lifted(sizes=(2, 3), repeat=3):
    """Rows: every marginal of the classic smokers by ground exact and by lifted."""
    rows = []
    for n in sizes:
        mln = _with_domain(CLASSIC, n)
        q = ("Smokes", "Cancer", "Friends")
        t_exact, exact = _best(lambda: query(mln, None, queries=q, method="exact",
                                             max_worlds=2 ** 24), repeat)
        t_lifted, lifted = _best(lambda: query(mln, None, queries=q, method="lifted"), repeat)
        diff = max(abs(lifted.marginals[k] - v) for k, v in exact.marginals.items())
        rows.append({"n": n, "ground_atoms": exact.n_ground_atoms,
                     "worlds": exact.diagnostics["worlds"], "exact_s": t_exact,
                     "lifted_s": t_lifted, "ratio": t_exact / t_lifted, "max_diff": diff,
                     "p_smokes": lifted["Smokes(P0)"], "p_cancer": lifted["Cancer(P0)"]})
    return rows


def lifted_scaling(sizes=(10, 100, 1000, 10_000, 100_000, 1_000_000), repeat=3):
    """Rows: lifted marginals of every Smokes and Cancer atom plus Friends(P0,P1)."""
    rows = []
    for n in sizes:
        mln = _with_domain(CLASSIC, n)
        q = ("Smokes", "Cancer", "Friends(P0,P1)")
        cpu = []

        def run():
            c0 = time.process_time()
            out = query(mln, None, queries=q, method="lifted")
            cpu.append(time.process_time() - c0)
            return out

        t, r = _best(run, repeat)
        # ru_maxrss only grows: with sizes in ascending order it is this size's peak (the
        # process's imports and the smaller sizes included)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        rows.append({"n": n, "answers": len(r.marginals), "lifted_s": t, "lifted_cpu_s": min(cpu),
                     "peak_rss_mib": peak,
                     "p_smokes": r["Smokes(P0)"], "p_cancer": r["Cancer(P0)"],
                     "p_friends": r["Friends(P0,P1)"], "log_z": r.diagnostics["log_z"],
                     "count_vectors": r.diagnostics["count_vectors"]})
    return rows


def cli_row(n=10_000, repeat=3):
    """The whole command line on an n-person file: process start, parse, count, print."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"smokers{n}.mln"
        path.write_text(CLASSIC + "person = {" + ", ".join(f"P{i}" for i in range(n)) + "}\n")
        cmd = [str(MLNPLAN_PY), "-m", "mlnplan", "query", str(path), "-q", "Smokes,Cancer",
               "--method", "lifted", "--json"]
        best, out = math.inf, None
        for _ in range(repeat):
            t = time.perf_counter()
            out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
            best = min(best, time.perf_counter() - t)
        data = json.loads(out)
        answers = (data["databases"][0] if "databases" in data else data)["marginals"]
    return {"n": n, "wall_s": best, "answers": len(answers), "command": " ".join(
        ["mlnplan", "query", f"smokers{n}.mln", "-q", "Smokes,Cancer", "--method", "lifted",
         "--json"])}


def peer_rows(sizes=(10, 20, 50, 100), repeat=1, timeout=300):
    """Rows: ln Z by lifted (log_partition) and by the peer, same model and n."""
    rows = []
    if not PEER_PY.exists():
        return [{"skipped": f"no peer venv at {PEER_PY.parent.parent} (run "
                            "benchmarks/peers/setup_wfomc.sh)"}]
    driver = HERE / "peers" / "wfomc_driver.py"
    for name, (ours, theirs) in PEER_MODELS.items():
        for n in sizes:
            mln = _with_domain(ours, n)
            t_ours, lz = _best(lambda: log_partition(mln), max(3, repeat))
            with tempfile.TemporaryDirectory() as tmp:
                path = Path(tmp) / "model.mln"
                path.write_text(theirs + f"\nperson = {n}\n")
                try:
                    proc = subprocess.run([str(PEER_PY), str(driver), str(path), "--repeat",
                                           str(repeat)], capture_output=True, text=True,
                                          timeout=timeout, cwd=tmp)
                except subprocess.TimeoutExpired:
                    rows.append({"model": name, "n": n, "lifted_s": t_ours, "log_z": lz,
                                 "peer_s": None, "note": f"peer timed out after {timeout} s"})
                    continue
            if proc.returncode != 0:
                tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
                rows.append({"model": name, "n": n, "lifted_s": t_ours, "log_z": lz,
                             "peer_s": None, "note": f"peer failed: {tail}"})
                continue
            peer = json.loads(proc.stdout.strip().splitlines()[-1])
            rows.append({"model": name, "n": n, "lifted_s": t_ours, "log_z": lz,
                         "peer_s": peer["seconds"], "peer_log_z": peer["log_count"],
                         "ratio": peer["seconds"] / t_ours,
                         "rel_diff": abs(peer["log_count"] - lz) / abs(lz)})
    return rows


def rows(*, quick=False):
    """Every measured row, by section (``quick``: smaller sizes, for a smoke run)."""
    return {
        "ground": ground_vs_lifted(sizes=(2,) if quick else (2, 3)),
        "scaling": lifted_scaling(sizes=(10, 1000) if quick else
                                  (10, 100, 1000, 10_000, 100_000, 1_000_000)),
        "cli": [cli_row(n=1000 if quick else 10_000, repeat=1 if quick else 3)],
        "peer": peer_rows(sizes=(10,) if quick else (10, 20, 50, 100)),
    }


def render(sections) -> str:
    out = ["# Lifted exact inference (method=\"lifted\") vs ground exact and the WFOMC peer",
           "",
           f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
           f"{platform.python_version()}; times are the best of 3 (peer: 1 run) while other "
           "jobs may have run. Reproduce: `.venv/bin/python benchmarks/lifted.py` (peer: "
           "`bash benchmarks/peers/setup_wfomc.sh` first).", "",
           "## Lifted vs ground exact (classic smokers, every marginal of Smokes, Cancer, "
           "Friends)", "",
           "| n | ground atoms | worlds enumerated | exact s | lifted s | exact / lifted | "
           "max abs difference | P(Smokes) | P(Cancer) |",
           "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sections["ground"]:
        out.append(f"| {r['n']} | {r['ground_atoms']} | {r['worlds']} | {r['exact_s']:.4f} | "
                   f"{r['lifted_s']:.4f} | {r['ratio']:.0f}x | {r['max_diff']:.1e} | "
                   f"{r['p_smokes']:.5f} | {r['p_cancer']:.5f} |")
    out += ["", "## Lifted vs domain size (Smokes, Cancer: every atom; Friends(P0,P1))", "",
            "Peak RSS: of the benchmark process after that size (sizes in ascending order, so "
            "the imports and the smaller sizes are included).", "",
            "| n | answers | lifted s | CPU s | peak RSS MiB | count vectors | ln Z | P(Smokes) | "
            "P(Cancer) | P(Friends(P0,P1)) |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sections["scaling"]:
        cpu = f"{r['lifted_cpu_s']:.4f}" if "lifted_cpu_s" in r else ""
        rss = f"{r['peak_rss_mib']:.0f}" if "peak_rss_mib" in r else ""
        out.append(f"| {r['n']} | {r['answers']} | {r['lifted_s']:.4f} | {cpu} | {rss} | "
                   f"{r['count_vectors']} "
                   f"| {r['log_z']:.6g} | {r['p_smokes']:.6f} | {r['p_cancer']:.6f} | "
                   f"{r['p_friends']:.6f} |")
    for r in sections["cli"]:
        out += ["", f"Whole command line, n = {r['n']} (process start, parse, count, "
                    f"{r['answers']} answers as JSON): **{r['wall_s']:.2f} s** — "
                    f"`{r['command']}`."]
    out += ["", "## Lifted vs the WFOMC peer (ln Z; peer: yuanhong-wang/WFOMC fastv2)", ""]
    peer = sections["peer"]
    if peer and "skipped" in peer[0]:
        out.append(f"Skipped: {peer[0]['skipped']}.")
    else:
        out += ["| model | n | lifted s | peer s | peer / lifted | ln Z (lifted) | "
                "relative difference of ln Z |", "|---|---:|---:|---:|---:|---:|---:|"]
        for r in peer:
            if r.get("peer_s") is None:
                out.append(f"| {r['model']} | {r['n']} | {r['lifted_s']:.4f} | — | — | "
                           f"{r['log_z']:.10g} | {r['note']} |")
            else:
                out.append(f"| {r['model']} | {r['n']} | {r['lifted_s']:.4f} | "
                           f"{r['peer_s']:.3f} | {r['ratio']:.0f}x | {r['log_z']:.10g} | "
                           f"{r['rel_diff']:.1e} |")
    return "\n".join(out) + "\n"


def bench(results_dir: Path) -> Path:
    """Run everything and write ``results_dir/lifted.md`` (for ``benchmarks/run.py``)."""
    results_dir = Path(results_dir)
    results_dir.mkdir(parents=True, exist_ok=True)
    path = results_dir / OUT_NAME
    path.write_text(render(rows()))
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--quick", action="store_true", help="small sizes only (a smoke run)")
    ap.add_argument("--only", choices=("scaling", "cli"), default=None,
                    help="one section, printed and not written: lifted alone against n, or "
                         "the whole command line (with --sizes)")
    ap.add_argument("--sizes", default="10000", help="--only: comma-separated n")
    args = ap.parse_args(argv)
    if args.only:
        sizes = tuple(int(n) for n in args.sizes.split(",") if n.strip())
        sections = {"ground": [], "scaling": [], "cli": [], "peer": [{"skipped": "not run"}]}
        if args.only == "scaling":
            sections["scaling"] = lifted_scaling(sizes=sizes)
        else:
            sections["cli"] = [cli_row(n=n) for n in sizes]
        sys.stdout.write(render(sections))
        return 0
    text = render(rows(quick=args.quick))
    if args.quick:
        sys.stdout.write(text)
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / OUT_NAME).write_text(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
