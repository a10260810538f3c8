"""tools/mutation.py never removes what it did not write, and a rerun never mixes the mutants
of another version of the module (issue 27)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("wrenchplan_mutation_tool", ROOT / "tools" / "mutation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_a_folder_it_did_not_write_is_left_alone(tool, tmp_path):
    mine = tmp_path / "work"
    mine.mkdir()
    (mine / "thesis.tex").write_text("a user's file")
    with pytest.raises(SystemExit, match="was not written by tools/mutation.py"):
        tool.prepare(mine, ["wrenchplan/model.py"], ["tests/test_model.py"])
    assert (mine / "thesis.tex").read_text() == "a user's file"
    link = tmp_path / "link"
    link.symlink_to(mine)
    with pytest.raises(SystemExit, match="was not written"):
        tool.prepare(link, ["wrenchplan/model.py"], ["tests/test_model.py"])
    assert link.is_symlink() and (mine / "thesis.tex").is_file()


def test_a_rerun_needs_its_own_run_and_the_same_module(tool, tmp_path):
    with pytest.raises(SystemExit, match="holds no run"):
        tool.refresh(tmp_path, ["wrenchplan/model.py"], [])
    (tmp_path / tool.MARK).write_text("")
    target = "wrenchplan/statics/wrench_space.py"
    (tmp_path / target).parent.mkdir(parents=True)
    (tmp_path / target).write_text((ROOT / target).read_text() + "\n# another version\n")
    with pytest.raises(SystemExit, match="wrench_space.py changed since the run"):
        tool.refresh(tmp_path, [target], [])
    assert not (tmp_path / "tests").exists()     # nothing copied before the refusal


def test_the_killed_mutants_of_every_earlier_run_are_kept(tool, tmp_path):
    tool._killed_before(tmp_path, {"m.a__mutmut_1": "killed", "m.a__mutmut_2": "survived"})
    tool._killed_before(tmp_path, {"m.a__mutmut_1": "not checked", "m.a__mutmut_2": "killed"})
    assert json.loads((tmp_path / tool.KILLED_BEFORE).read_text()) == ["m.a__mutmut_1", "m.a__mutmut_2"]


def test_every_core_module_and_test_file_exists(tool):
    for module, tests in tool.CORE.items():
        assert tool.module_files([module])
        for t in tests:
            assert (ROOT / "tests" / t).is_file(), (module, t)
