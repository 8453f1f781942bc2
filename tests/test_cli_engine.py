"""The `mlnplan query` / `mlnplan check` sub-commands, run in-process through `main`."""

import json
from pathlib import Path

import pytest

from mlnplan.cli import main

DATA = Path(__file__).resolve().parent / "data" / "pracmln"
SMOKERS = str(DATA / "smokers" / "mlns" / "wts.pybpll.smoking-train-smoking.mln")
SMOKERS_DB = str(DATA / "smokers" / "dbs" / "smoking-test-smaller.db")


def _json(capsys, argv):
    """The JSON a command prints: one line, nothing else on stdout."""
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.endswith("\n") and out.count("\n") == 1, out
    return json.loads(out)


def _answer(capsys, argv):
    """`query --json` for one database: the one entry of "databases"."""
    out = _json(capsys, argv)
    assert set(out) == {"databases"} and len(out["databases"]) == 1
    return out["databases"][0]


def test_query_json_marginals(capsys):
    out = _answer(capsys, ["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes,Friends(Bob,Ann)",
                         "--json"])
    m = out["marginals"]
    assert set(m) == {"Smokes(Ann)", "Smokes(Bob)", "Friends(Bob,Ann)"}
    assert m["Smokes(Ann)"] == pytest.approx(0.4368, abs=1e-4)
    assert m["Friends(Bob,Ann)"] == pytest.approx(0.3763, abs=1e-4)


def test_query_table(capsys):
    assert main(["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes", "--ow-all"]) == 0
    out = capsys.readouterr().out
    assert "Smokes(Ann)  0.436830" in out and "ground factors" in out


def test_query_ground_formula(capsys):
    m = _answer(capsys, ["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes(Ann) v Smokes(Bob)",
                       "--ow-all", "--json"])["marginals"]
    assert m["Smokes(Ann) v Smokes(Bob)"] == pytest.approx(0.528921, abs=1e-5)


def test_query_map_json(capsys):
    out = _answer(capsys, ["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes,Cancer",
                         "--method", "map", "--seed", "1", "--json"])
    assert out["map"]["Cancer(Ann)"] == 1 and set(out["map"].values()) <= {0, 1}


def test_world_flags_change_the_answer(capsys):
    model = str(DATA / "alarm" / "mlns" / "alarm-kreator.mln")
    db = str(DATA / "alarm" / "dbs" / "query1.db")
    q = ["-q", "alarm,burglary"]
    ow = _answer(capsys, ["query", model, "--db", db, *q, "--ow-all", "--json"])
    cw = _answer(capsys, ["query", model, "--db", db, *q, "--json"])
    opened = _answer(capsys, ["query", model, "--db", db, *q, "--ow", "tornado", "--json"])
    assert ow["marginals"]["alarm(James)"] == pytest.approx(0.942027, abs=1e-5)
    assert cw["marginals"]["alarm(James)"] < 0.94
    for k, v in ow["marginals"].items():
        assert opened["marginals"][k] == pytest.approx(v, abs=1e-12)
    closed = _answer(capsys, ["query", model, "--db", db, *q, "--ow-all", "--cw", "tornado",
                            "--json"])
    for k, v in cw["marginals"].items():
        assert closed["marginals"][k] == pytest.approx(v, abs=1e-12)


def test_fuzzy_taxonomy(capsys):
    model = str(DATA / "taxonomies" / "mlns" / "wts.learned.taxonomy.mln")
    db = str(DATA / "taxonomies" / "dbs" / "evidence.db")
    m = _answer(capsys, ["query", model, "--db", db, "-q", "has_sense", "--logic", "fuzzy",
                       "--cw-all", "--grammar", "prac", "--json"])["marginals"]
    assert m["has_sense(w2,s4)"] == pytest.approx(0.575375, abs=1e-4)


def test_check_counts(capsys):
    assert main(["check", str(DATA / "alarm" / "mlns" / "alarm-noisyor.mln"), "--db",
                 str(DATA / "alarm" / "dbs" / "query1.db"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["predicates"] == 7 and out["formulas"] == 17 and out["hard_formulas"] == 1
    assert out["ground_atoms"] == 22 and out["ground_factors"] > 0


@pytest.mark.parametrize("argv,message", [
    (["query", SMOKERS, "--method", "gibbsy"], "known: exact"),
    (["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes,Friends", "--max-worlds", "4"],
     "worlds"),
    (["query", SMOKERS, "-q", "Smoke"], "not declared"),
    (["query", SMOKERS, "--cw", "Nope"], "Nope"),
    (["query", "/nonexistent/model.mln"], "model.mln"),
])
def test_errors_exit_2_with_a_message(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_hard_violation_exits_2(tmp_path, capsys):
    model = tmp_path / "m.mln"
    model.write_text("h(t)\ns(t)\nt = {A}\nh(x) => s(x).\n")
    evidence = tmp_path / "e.db"
    evidence.write_text("h(A)\n!s(A)\n")
    assert main(["query", str(model), "--db", str(evidence), "-q", "h"]) == 2
    assert "hard formula" in capsys.readouterr().err


def test_several_databases_are_answered_in_turn(tmp_path, capsys):
    evidence = tmp_path / "two.db"
    evidence.write_text("Cancer(Ann)\n!Cancer(Bob)\n!Friends(Ann,Bob)\n---\nSmokes(Ann)\n")
    out = _json(capsys, ["query", SMOKERS, "--db", str(evidence), "-q", "Smokes(Bob)",
                         "--ow-all", "--json"])
    first, second = (d["marginals"]["Smokes(Bob)"] for d in out["databases"])
    assert first == pytest.approx(0.244758, abs=1e-5)
    assert second > first
    assert main(["query", SMOKERS, "--db", str(evidence), "-q", "Smokes(Bob)"]) == 0
    assert "# database 2" in capsys.readouterr().out


def test_too_many_worlds_beyond_float_range_exits_2(tmp_path, capsys):
    # 1200 connected unknown atoms: 2**1200 worlds, more than a float can hold (QA G1: the
    # message formatted the count with :.3g and raised OverflowError instead)
    model = tmp_path / "wide.mln"
    model.write_text("person = {1,...,1200}\nSmokes(person)\nAll(person)\n"
                     "1.1 Smokes(x) => All(1)\n")
    assert main(["query", str(model), "-q", "Smokes"]) == 2
    err = capsys.readouterr().err
    assert "about 10^361 worlds" in err and "limit of 4194304" in err


@pytest.mark.parametrize("extra", [[], ["--ow-all"], ["--cw-all"], ["-q", "Smokes"],
                                   ["-q", "Smokes,Friends(Bob,Ann)"], ["-q", "Cancer(Carl)"],
                                   ["-q", "Smokes", "--semantics", "alchemy", "--ow-all"]])
def test_check_counts_are_those_query_reports(capsys, extra):
    # learning-engineer report: check printed 1 ground factor where query printed 4, because
    # check grounded without the query predicates (which query opens)
    base = [SMOKERS, "--db", SMOKERS_DB, *extra]
    checked = _json(capsys, ["check", *base, "--json"])
    assert main(["query", *base]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert (f"{checked['ground_atoms']} ground atoms, {checked['ground_factors']} ground factors"
            in last)


@pytest.mark.parametrize("option", [["--seed", "-1"], ["--max-worlds", "0"],
                                    ["--max-flips", "-3"], ["--restarts", "0"],
                                    ["--max-atoms", "0"], ["--max-groundings", "x"]])
def test_out_of_range_options_exit_2(capsys, option):
    with pytest.raises(SystemExit) as e:
        main(["query", SMOKERS, "--db", SMOKERS_DB, "--method", "map", *option])
    assert e.value.code == 2
    assert f"argument {option[0]}: expected a" in capsys.readouterr().err


def test_closed_stdout_ends_quietly(tmp_path):
    # QA G3: `mlnplan query ... | head -1` printed a BrokenPipeError traceback
    import subprocess
    import sys

    model = tmp_path / "many.mln"
    model.write_text("person = {1,...,3000}\nSmokes(person)\n1.1 Smokes(x)\n")
    for argv in (["query", str(model), "-q", "Smokes"], ["check", str(model)],
                 ["query", str(model), "-q", "Smokes", "--json"]):
        p = subprocess.Popen([sys.executable, "-m", "mlnplan", *argv], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE)
        p.stdout.close()  # the reader is gone before anything is written
        err = p.stderr.read().decode()
        assert p.wait(timeout=60) == 141, err
        assert "Traceback" not in err and "BrokenPipe" not in err


def test_map_cli_output_repeats_by_default(tmp_path, capsys):
    # QA G4: --seed defaulted to None, so ties came out differently from run to run
    from mlnplan.cli import build_parser

    from mlnplan.cli.engine import _method_options
    from mlnplan.inference import METHODS

    assert _method_options(build_parser().parse_args(["query", SMOKERS]), METHODS["map"])["seed"] == 0
    model = tmp_path / "ties.mln"
    model.write_text("t = {1,...,12}\nP(t)\nQ(t)\n1 P(x) <=> Q(x)\n")
    outs = {json.dumps(_answer(capsys, ["query", str(model), "--method", "map", "--json"])["map"])
            for _ in range(3)}
    assert len(outs) == 1


def test_json_has_one_shape_for_one_and_several_databases_with_diagnostics(tmp_path, capsys):
    # issue 8.20: one database printed {"marginals": ...}, several {"databases": [...]}, the
    # diagnostics were missing and the JSON spread over several lines
    evidence = tmp_path / "two.db"
    evidence.write_text("Cancer(Ann)\n!Cancer(Bob)\n!Friends(Ann,Bob)\n---\nSmokes(Ann)\n")
    one = _json(capsys, ["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes", "--json"])
    two = _json(capsys, ["query", SMOKERS, "--db", str(evidence), "-q", "Smokes", "--json"])
    mapped = _json(capsys, ["query", SMOKERS, "--db", str(evidence), "-q", "Smokes",
                            "--method", "map", "--json"])
    assert set(one) == set(two) == set(mapped) == {"databases"}
    assert len(one["databases"]) == 1 and len(two["databases"]) == 2
    for entry in one["databases"] + two["databases"]:
        assert set(entry) == {"marginals", "diagnostics"}
        d = entry["diagnostics"]
        assert d["method"] == "exact" and d["ground_atoms"] in (3, 8)
        assert d["ground_factors"] >= 0 and d["inference_seconds"] >= 0
        assert d["grounding_seconds"] >= 0 and "worlds" in d and "context" in d  # Result.diagnostics
    for entry in mapped["databases"]:
        assert set(entry) == {"map", "diagnostics"} and entry["diagnostics"]["method"] == "map"


def test_json_diagnostics_carry_whatever_the_method_reports(capsys, monkeypatch):
    import numpy as np

    from mlnplan.cli import engine
    from mlnplan.inference import Result

    r = Result(method="x", marginals={"P(A)": 0.25}, n_ground_atoms=1,
               diagnostics={"samples": np.int64(100), "r_hat": float("nan"),
                            "chains": np.array([0.2, 0.3]), "note": ("a", "b")})
    out = engine.result_json(r)
    assert out["diagnostics"]["samples"] == 100 and out["diagnostics"]["r_hat"] is None
    assert out["diagnostics"]["chains"] == [0.2, 0.3] and out["diagnostics"]["note"] == ["a", "b"]
    json.dumps(out, allow_nan=False)   # valid JSON, no NaN


def test_check_json_is_one_line(capsys):
    out = _json(capsys, ["check", SMOKERS, "--db", SMOKERS_DB, "--json"])
    assert out["ground_atoms"] == 8


def test_cw_on_a_queried_predicate_exits_2_with_the_reason(capsys):
    # issue 8.3: every answer was 0, silently
    assert main(["query", SMOKERS, "--db", SMOKERS_DB, "-q", "Smokes", "--cw", "Smokes"]) == 2
    err = capsys.readouterr().err
    assert "Smokes is queried and closed" in err and "would be 0" in err
    assert len(err.strip().splitlines()) == 1


def test_query_help_names_every_method_and_the_sampler_defaults(capsys):
    # --help listed no wcsp and no sampler defaults; the numbers are written in the help text
    # (importing the inference registry would make --help import numpy), so they are checked
    # here against the methods' declarations
    import re

    from mlnplan.inference import METHODS, MODEL_METHODS

    with pytest.raises(SystemExit):
        main(["query", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    method_help = text[text.index("--method METHOD inference method"):text.index("--json print")]
    for name in [*METHODS, *MODEL_METHODS]:
        assert re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", method_help), name
    for flag, dest in (("--samples", "samples"), ("--burn-in", "burn_in"),
                       ("--chains", "chains"), ("--thin", "thin")):
        default = METHODS["gibbs"].resolve({})[dest]
        assert METHODS["mcsat"].resolve({})[dest] == default
        flag_help = text[text.index(f"{flag} N samplers"):]
        flag_help = flag_help[:flag_help.index(")") + 1]
        assert re.search(rf"default {default}\)", flag_help), (flag, flag_help)
