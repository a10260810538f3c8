"""The report's polytope and vertex figures drawn in a forked child (:mod:`wrenchplan.beside`)
give the same files to the byte as drawn in one process: two builds in two processes are
identical (so the SVGs carry no date and no random element ids)."""

from __future__ import annotations

import pytest

import wrenchplan.report.build as build
from wrenchplan.api import solve_file
from wrenchplan.beside import beside, can_fork
from wrenchplan.io.plan_file import load_plan
from wrenchplan.io.solution_file import write_plan
from conftest import TINY_TASK


def _files(stored, fork, monkeypatch, started=None):
    def spy(fn, *args):
        handle = beside(fn, *args, fork=fork)
        if started is not None:
            started.append(handle.forked)
        return handle

    monkeypatch.setattr(build, "beside", spy)
    return build.make_report(stored)


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny") / "sol"
    folder.mkdir()
    write_plan(solve_file(TINY_TASK), folder, ("ply",))
    return load_plan(folder)


@pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and no other threads")
def test_forked_drawing_gives_the_same_report(stored, monkeypatch):
    started = []
    here, forked = (_files(stored, f, monkeypatch, started) for f in (False, True))
    assert started == [False, True]  # the second build did fork
    svgs = [k for k in here if k.endswith(".svg")]
    assert svgs and any(k.endswith(".png") for k in here) and "report.html" in here
    assert sorted(here) == sorted(forked)
    for name in here:
        assert here[name] == forked[name], name
    assert all(b"<dc:date>" not in here[k] for k in svgs)


@pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and no other threads")
def test_errors_on_either_side_come_back_and_leave_no_child(stored, monkeypatch):
    import multiprocessing

    def broken(*args):
        raise RuntimeError("a drawing bug")

    monkeypatch.setattr(build, "polytope_blocks", broken)  # in the child
    with pytest.raises(RuntimeError, match="a drawing bug") as info:
        _files(stored, True, monkeypatch)
    assert "in the forked helper" in "\n".join(info.value.__notes__)
    monkeypatch.undo()
    monkeypatch.setattr(build, "configuration_blocks", broken)  # in the parent, the child still drawing
    with pytest.raises(RuntimeError, match="a drawing bug"):
        _files(stored, True, monkeypatch)
    assert not multiprocessing.active_children()
