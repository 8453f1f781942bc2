"""The on-disk cache of parsed .mln files (mlnplan.syntax.parse_cache)."""

from pathlib import Path

import pytest

import mlnplan
from mlnplan.syntax import parse_cache
from mlnplan.syntax.parse_cache import parse_file


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MLNPLAN_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("MLNPLAN_NO_PARSE_CACHE", raising=False)
    return tmp_path / "cache" / "mln"


def _model(tmp_path):
    (tmp_path / "decl.mln").write_text("Smokes(person)\nCancer(person)\n")
    main = tmp_path / "model.mln"
    main.write_text('#include "decl.mln"\n1.5 Smokes(x) => Cancer(x)\n')
    return main


def _no_parsing(monkeypatch):
    import mlnplan.syntax.mln_parser as mp

    def refuse(*args, **kwargs):
        raise AssertionError("parsed again")

    monkeypatch.setattr(mp, "build_mln", refuse)


def test_a_kept_parse_is_read_back_and_equals_the_parse(tmp_path, cache, monkeypatch):
    main = _model(tmp_path)
    first = parse_file(main, min_seconds=0.0)
    assert len(list(cache.glob("*.pickle"))) == 1
    with monkeypatch.context() as m:
        _no_parsing(m)
        again = parse_file(main, min_seconds=0.0)
    assert again == first and [p.name for p in again.predicates] == ["Smokes", "Cancer"]


def test_an_edited_include_or_model_is_parsed_again(tmp_path, cache):
    main = _model(tmp_path)
    parse_file(main, min_seconds=0.0)
    (tmp_path / "decl.mln").write_text("Smokes(person)\nCancer(person)\nFriends(person, person)\n")
    assert [p.name for p in parse_file(main, min_seconds=0.0).predicates] == ["Smokes", "Cancer", "Friends"]
    main.write_text('#include "decl.mln"\n2.0 Smokes(x) => Cancer(x)\n')
    assert parse_file(main, min_seconds=0.0).formulas[0].weight == 2.0
    assert len(list(cache.glob("*.pickle"))) == 1    # the edited file's parse replaced the old one
    (tmp_path / "decl.mln").unlink()                 # an include gone: the error, not the old parse
    with pytest.raises(mlnplan.errors.IncludeError):
        parse_file(main, min_seconds=0.0)


def test_fast_parses_are_not_kept_and_the_cache_can_be_off(tmp_path, cache, monkeypatch):
    main = _model(tmp_path)
    mlnplan.load_mln(main)                           # milliseconds: below MIN_SECONDS
    assert not list(cache.glob("*.pickle"))
    monkeypatch.setenv("MLNPLAN_NO_PARSE_CACHE", "1")
    parse_file(main, min_seconds=0.0)
    assert not cache.exists() or not list(cache.glob("*.pickle"))


def test_a_damaged_entry_falls_back_to_parsing(tmp_path, cache):
    main = _model(tmp_path)
    first = parse_file(main, min_seconds=0.0)
    [entry] = cache.glob("*.pickle")
    entry.write_bytes(b"not a pickle")
    assert parse_file(main, min_seconds=0.0) == first


def test_options_are_part_of_the_key(tmp_path, cache):
    main = _model(tmp_path)
    parse_file(main, min_seconds=0.0, grammar="alchemy")
    parse_file(main, min_seconds=0.0, grammar="prac")
    assert len(list(cache.glob("*.pickle"))) == 2
    assert parse_cache.MIN_SECONDS > 0


def test_a_project_model_is_kept_too(cache, monkeypatch):
    from conftest import ROOT
    from mlnplan.syntax.project import load_project_mln, read_project

    monkeypatch.setattr(parse_cache, "MIN_SECONDS", 0.0)
    project = read_project(ROOT / "tests" / "data" / "pracmln" / "projects" / "smokers.pracmln")
    first = load_project_mln(project)
    assert len(list(cache.glob("*.pickle"))) == 1
    with monkeypatch.context() as m:
        _no_parsing(m)
        assert load_project_mln(project) == first
