"""CLI plumbing: -q/-v anywhere, exit codes (3 for numerical failures), lazy imports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.errors import SolverError

ROOT = Path(__file__).resolve().parents[1]
TINY_TASK = ROOT / "tests" / "data" / "tiny_task.yaml"


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


def test_quiet_after_the_subcommand(tmp_path, capfd):
    res = run("solve", TINY_TASK, "--out", tmp_path / "a", "-q")
    assert res.exit_code == 0, res.output
    assert "ik:" not in res.stderr and "config (round" not in res.stderr


def test_default_progress_and_verbose_detail(tmp_path):
    res = run("solve", TINY_TASK, "--out", tmp_path / "a")
    assert res.exit_code == 0
    assert "config (round 0)" in res.stderr and "ik: seed 0" not in res.stderr
    res = run("solve", TINY_TASK, "--out", tmp_path / "b", "-v")
    assert res.exit_code == 0
    assert "ik: seed 0" in res.stderr and "config (round 0)" in res.stderr
    res = run("-v", "solve", TINY_TASK, "--out", tmp_path / "c")
    assert "ik: seed 0" in res.stderr


def test_formats_parsed_once_with_one_message(tmp_path):
    res = run("solve", TINY_TASK, "--out", tmp_path / "a", "--formats", "ply,obj")
    assert res.exit_code == 2 and "--formats" in res.output and "obj" in res.output
    assert not (tmp_path / "a").exists()


def test_numerical_failure_exits_3(tmp_path, monkeypatch):
    import wrenchplan.solve.algorithm as solve_mod

    def boom(*a, **k):
        raise SolverError("nlopt failed: roundoff-limited")

    monkeypatch.setattr(solve_mod, "solve_task", boom)
    res = run("solve", TINY_TASK, "--out", tmp_path / "a")
    assert res.exit_code == 3 and "nlopt failed" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "a").exists()


def test_help_imports_no_numerical_stack():
    code = ("import sys; from wrenchplan.cli.main import cli\n"
            "try:\n    cli(['--help'])\nexcept SystemExit:\n    pass\n"
            "bad = [m for m in ('numpy', 'pinocchio', 'matplotlib', 'scipy', 'nlopt') if m in sys.modules]\n"
            "print('LOADED', bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "LOADED []" in out
    for name in ("solve", "check-polytope", "verify", "report"):
        assert name in out


@pytest.mark.parametrize("args", [["solve", "--help"], ["verify", "--help"], ["check-polytope", "--help"]])
def test_subcommand_help(args):
    res = run(*args)
    assert res.exit_code == 0 and "Usage" in res.output
