"""The report's polytope and vertex figures drawn in a forked child (:mod:`wrenchplan.beside`)
give the same files to the byte as drawn in one process: two builds in two processes are
identical (so the SVGs carry no date and no random element ids)."""

from __future__ import annotations

import pytest

import wrenchplan.report.build as build
from wrenchplan.algorithm import solve_file
from wrenchplan.beside import beside, can_fork
from wrenchplan.io.plan_file import load_plan
from wrenchplan.io.solution_file import write_plan
from conftest import TINY_TASK


def _files(stored, fork, monkeypatch):
    monkeypatch.setattr(build, "beside", lambda fn, *args: beside(fn, *args, fork=fork))
    return build.make_report(stored)


@pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and no other threads")
def test_forked_drawing_gives_the_same_report(tmp_path, monkeypatch):
    folder = tmp_path / "sol"
    folder.mkdir()
    write_plan(solve_file(TINY_TASK), folder, ("ply",))
    stored = load_plan(folder)
    here, forked = (_files(stored, f, monkeypatch) for f in (False, True))
    svgs = [k for k in here if k.endswith(".svg")]
    assert svgs and any(k.endswith(".png") for k in here) and "report.html" in here
    assert sorted(here) == sorted(forked)
    for name in here:
        assert here[name] == forked[name], name
    assert all(b"<dc:date>" not in here[k] for k in svgs)
