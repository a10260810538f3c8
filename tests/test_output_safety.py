"""Never lose a user's file (issue 20): names are labels, ``--out`` is resolved before it is
checked, ``--overwrite`` replaces only what wrenchplan wrote, Ctrl-C says what was written, map
workers die with the map. Each case was reproduced on the code before these rules."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wrenchplan.cli.main import cli
from wrenchplan.io import atomic, ownership
from wrenchplan.io.schema import is_label, label_from_stem
from conftest import ROOT, TINY_STATE, TINY_TASK

TINY_ROBOT = ROOT / "robots" / "tiny.yaml"


def run(*args):
    return CliRunner().invoke(cli, ["-q", *map(str, args)])


def snapshot(top: Path) -> dict:
    """Every file and folder below ``top``: path -> content hash (folders: 'dir', links: target)."""
    out = {}
    for root, dirs, files in os.walk(top):
        for d in dirs:
            p = Path(root) / d
            out[str(p)] = f"link:{os.readlink(p)}" if p.is_symlink() else "dir"
        for f in files:
            p = Path(root) / f
            out[str(p)] = f"link:{os.readlink(p)}" if p.is_symlink() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def kept(before: dict, after: dict) -> list:
    """The paths of ``before`` that are gone or changed in ``after``."""
    return [p for p, h in before.items() if after.get(p) != h]


def user_tree(top: Path) -> Path:
    """A sandbox of user files: ``top/work`` (the current folder) with src/, a/existing/,
    reports/ holding a user's folder and file, and ``top/outside``. Returns the task file."""
    work = top / "work"
    for rel, text in {"work/src/a.py": "print(1)\n", "work/a/existing/notes.txt": "mine\n",
                      "work/reports/user_folder/data.csv": "1,2\n", "work/reports/readme.txt": "keep\n",
                      "work/runs/old/run.txt": "x\n", "outside/keep.txt": "keep\n", "work/src/.hidden": "h"}.items():
        (top / rel).parent.mkdir(parents=True, exist_ok=True)
        (top / rel).write_text(text)
    (work / "link_to_src").symlink_to(work / "src")
    task = yaml.safe_load(TINY_TASK.read_text())
    task["robot"] = str(TINY_ROBOT)
    (work / "task.yaml").write_text(yaml.safe_dump(task))
    return work / "task.yaml"


def with_name(task: Path, name) -> Path:
    data = yaml.safe_load(task.read_text())
    data["name"] = name
    task.write_text(yaml.safe_dump(data, allow_unicode=True))
    return task


# -- names are labels ------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["x/../../src", "", "..", ".", "/abs/path", "a/b", ".hidden", "-x", "é" * 3,
                                  "a" * 65, "a b"])
def test_a_task_name_that_is_not_a_label_is_refused_naming_the_file_and_key(tmp_path, monkeypatch, name):
    task = with_name(user_tree(tmp_path), name)
    monkeypatch.chdir(task.parent)
    before = snapshot(tmp_path)
    for extra in ([], ["--overwrite"]):
        res = run("solve", task, *extra)
        assert res.exit_code == 2 and "key 'name'" in res.output and str(task) in res.output, res.output
        assert "Traceback" not in res.output
    assert snapshot(tmp_path) == before


def test_an_absolute_name_cannot_replace_a_folder_elsewhere(tmp_path, monkeypatch):
    task = with_name(user_tree(tmp_path), str(tmp_path / "outside"))
    monkeypatch.chdir(task.parent)
    before = snapshot(tmp_path)
    res = run("solve", task, "--overwrite")
    assert res.exit_code == 2 and "not a valid name" in res.output, res.output
    assert snapshot(tmp_path) == before


def test_a_scenario_or_robot_name_that_is_a_path_is_refused(tmp_path, monkeypatch):
    user_tree(tmp_path)
    monkeypatch.chdir(tmp_path / "work")
    spec = yaml.safe_load(TINY_ROBOT.read_text())
    spec["name"], spec["urdf"] = "x/../../escaped_modes", str(TINY_ROBOT.parent / spec["urdf"])
    Path("robot.yaml").write_text(yaml.safe_dump(spec))
    scen = yaml.safe_load((ROOT / "scenarios" / "push_x.yaml").read_text())
    scen["name"], scen["robot"] = "../../escaped_run", str(ROOT / "robots" / "mast_iiwa.yaml")
    Path("scen.yaml").write_text(yaml.safe_dump(scen))
    before = snapshot(tmp_path)
    for args in (["robot", "robot.yaml"], ["modes", "robot.yaml"], ["simulate", "scen.yaml"]):
        res = run(*args, "--overwrite")
        assert res.exit_code == 2 and "key 'name'" in res.output and "not a valid name" in res.output, (args, res.output)
    assert snapshot(tmp_path) == before and not (tmp_path / "escaped_modes").exists()


def test_a_name_from_the_file_stem_is_made_safe():
    assert label_from_stem("..") == "unnamed" and label_from_stem(".task") == "task"
    assert label_from_stem("my task (v2)") == "my_task__v2_" and is_label(label_from_stem("x" * 300))


# -- every default output lies directly inside reports/ (issue 26) ---------------------------------

def test_every_default_output_lies_directly_inside_reports():
    """``reports/`` is the one default root (ignored by .gitignore, README "Where outputs go")."""
    assert atomic.DEFAULT_ROOTS == ("reports",) and "reports/*" in (ROOT / ".gitignore").read_text().split()
    expected = {"solve": "reports/x", "robot": "reports/robot_x", "simulate": "reports/sim_x", "modes": "reports/modes_x"}
    assert {c: atomic.default_output(c, "x") for c in expected} == {c: Path(p) for c, p in expected.items()}
    with pytest.raises(Exception, match="not a valid name"):
        atomic.default_output("simulate", "../x")
    readme = (ROOT / "README.md").read_text()
    table = readme[readme.index("### Where outputs go"):]
    for command, folder in (("solve", "reports/<task name>/"), ("robot", "reports/robot_<robot name>/"),
                            ("simulate", "reports/sim_<scenario name>/"), ("modes", "reports/modes_<robot name>/")):
        assert f"`{folder}`" in table.split(f"| `{command} ")[1].split("\n")[0], command


def test_each_command_writes_by_default_where_the_table_says(monkeypatch):
    """The folder each command checks (and then writes) without --out, before any work."""
    from wrenchplan.api import commands

    class Checked(Exception):
        pass

    def refuse(path, *args, **kwargs):
        raise Checked(Path(path))

    monkeypatch.setattr(commands, "check_writable", refuse)
    calls = {"solve": lambda: commands.solve_and_write(TINY_TASK),
             "robot": lambda: commands.describe_robot(TINY_ROBOT),
             "simulate": lambda: commands.simulate_scenario(ROOT / "scenarios" / "push_x.yaml"),
             "modes": lambda: commands.modes_to(ROOT / "robots" / "mast_iiwa.yaml")}
    names = {"solve": "tiny_box", "robot": "tiny", "simulate": "push_x", "modes": "mast_iiwa"}
    for command, call in calls.items():
        with pytest.raises(Checked) as exc:
            call()
        assert exc.value.args[0] == atomic.default_output(command, names[command]), command
        assert exc.value.args[0].parts[0] == "reports"
    assert "reports/sim_<scenario name>" in " ".join(run("simulate", "--help").output.split())


def test_a_user_folder_named_like_the_old_default_root_is_a_user_folder(tmp_path, monkeypatch):
    """``runs/`` (simulate's default before issue 26) is no default root now: ``--out runs``
    holding a user's files is refused as any folder wrenchplan did not write."""
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    before = snapshot(tmp_path)
    res = run("solve", task, "--out", "runs", "--overwrite")
    assert res.exit_code == 2 and "not written by wrenchplan" in res.output, res.output
    res = run("solve", task, "--out", "reports", "--overwrite")
    assert res.exit_code == 2 and "default output folder itself" in res.output, res.output
    assert snapshot(tmp_path) == before


# -- --out is resolved before it is checked -------------------------------------------------------

def test_out_through_a_missing_folder_and_dotdot_is_the_existing_folder(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    before = snapshot(tmp_path)
    res = run("solve", task, "--out", "a/missing/../existing")
    assert res.exit_code == 2 and "exists already" in res.output, res.output
    res = run("solve", task, "--out", "a/missing/../existing", "--overwrite")
    assert res.exit_code == 2 and "not written by wrenchplan" in res.output, res.output
    assert snapshot(tmp_path) == before  # nor was a/missing/ made


def test_out_that_is_the_default_root_or_a_user_folder_is_never_replaced(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    before = snapshot(tmp_path)
    for out in ("reports", "runs", "src", "link_to_src", str(tmp_path / "outside"), "reports/user_folder",
                "task.yaml"):
        res = run("solve", task, "--out", out, "--overwrite")
        assert res.exit_code == 2 and "--out" in res.output and "Traceback" not in res.output, (out, res.output)
    assert snapshot(tmp_path) == before


# -- --overwrite replaces only what wrenchplan wrote -----------------------------------------------

def test_overwrite_replaces_a_plan_with_its_verify_and_report_but_not_a_user_file_added_to_it(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    assert run("solve", task, "--out", "plan").exit_code == 0
    assert run("report", "plan").exit_code == 0
    assert run("check-polytope", "plan", "--out", "plan/check").exit_code == 0
    assert run("solve", task, "--out", "plan", "--overwrite").exit_code == 0  # all of it wrenchplan's
    Path("plan/inputs/my_notes.txt").write_text("mine")
    res = run("solve", task, "--out", "plan", "--overwrite")
    assert res.exit_code == 2 and "inputs/my_notes.txt" in res.output, res.output
    assert Path("plan/inputs/my_notes.txt").read_text() == "mine"
    Path("plan/inputs/my_notes.txt").unlink()
    Path("plan/report.html").write_text("written by hand")  # not in the plan's marker: the user's
    res = run("report", "plan", "--overwrite")
    assert res.exit_code == 2 and "report.html" in res.output and "did not write" in res.output, res.output
    assert Path("plan/report.html").read_text() == "written by hand"
    Path("plan/report.html").unlink()
    assert run("report", "plan").exit_code == 0 and run("report", "plan", "--overwrite").exit_code == 0
    assert not list(Path(".").glob(".*old*")) and not list(Path(".").glob(".*tmp*"))


def test_report_does_not_replace_a_report_file_it_did_not_write(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    assert run("solve", task, "--out", "plan").exit_code == 0
    Path("plan/figures").mkdir()
    Path("plan/figures/my_drawing.svg").write_text("<svg/>")
    res = run("report", "plan", "--overwrite")
    assert res.exit_code == 2 and "figures/my_drawing.svg" in res.output, res.output
    assert Path("plan/figures/my_drawing.svg").read_text() == "<svg/>" and not Path("plan/report.html").exists()


def test_overwrite_through_a_symlink_replaces_the_target_and_leaves_nothing_behind(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    assert run("solve", task, "--out", "real_plan").exit_code == 0
    Path("plan_link").symlink_to("real_plan")
    res = run("solve", task, "--out", "plan_link", "--overwrite")
    assert res.exit_code == 0, res.output
    assert Path("plan_link").is_symlink() and (Path("real_plan") / "solution.json").is_file()
    assert not [p for p in Path(".").iterdir() if p.name.startswith(".")]


def test_an_output_that_could_not_be_removed_is_refused_before_any_work(tmp_path, monkeypatch):
    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)
    assert run("solve", task, "--out", "plan").exit_code == 0
    before = snapshot(tmp_path)
    real = os.access
    blocked = str((Path("plan") / "inputs").resolve())
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if str(p) == blocked else real(p, mode, **kw))
    res = run("solve", task, "--out", "plan", "--overwrite")
    assert res.exit_code == 2 and "not writable" in res.output and "nothing was changed" in res.output, res.output
    assert snapshot(tmp_path) == before


def test_remains_that_could_not_be_removed_are_named(tmp_path, monkeypatch):
    (tmp_path / "out").mkdir()
    ownership.mark(tmp_path / "out", "test")
    real = shutil.rmtree

    def failing(path, *a, **kw):
        if ".old-" in str(path):
            handler = kw.get("onexc") or kw.get("onerror")
            handler(os.unlink, str(path), PermissionError(13, "Permission denied") if "onexc" in kw
                    else (PermissionError, PermissionError(13, "Permission denied"), None))
            return
        real(path, *a, **kw)

    monkeypatch.setattr(atomic.shutil, "rmtree", failing)
    with pytest.raises(Exception) as info:
        with atomic.atomic_output_dir(tmp_path / "out", overwrite=True) as tmp:
            (tmp / "x").write_text("new")
    assert "remains" in str(info.value) and ".out.old-" in str(info.value)
    assert (tmp_path / "out" / "x").read_text() == "new"


# -- Ctrl-C says what was written ------------------------------------------------------------------

def test_ctrl_c_in_solve_verify_names_the_plan_it_kept(tmp_path, monkeypatch):
    import wrenchplan.api.commands

    task = user_tree(tmp_path)
    monkeypatch.chdir(task.parent)

    def interrupted(*a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(wrenchplan.api.commands, "verify", interrupted)
    res = CliRunner().invoke(cli, ["-q", "solve", str(task), "--out", "plan", "--verify"])
    assert res.exit_code == 130
    assert "no output written" not in res.output and "plan" in res.output and "complete" in res.output, res.output
    assert Path("plan/solution.json").is_file() and not Path("plan/verify").exists()
    res = CliRunner().invoke(cli, ["-q", "solve", str(task), "--out", "plan2", "--verify"])
    assert "interrupted; written before the interrupt (complete): plan2;" in res.output  # this command's only


# -- the property: no command deletes or changes a file it did not write ----------------------------

NAMES = st.one_of(st.sampled_from(["..", "/", "", ".", "x/../../src", "../outside", "src", "reports", "ok_name",
                                   "/tmp", "a" * 300, "ünïcødé", "name\x00nul", "..hidden", "a/b"]),
                  st.text(min_size=0, max_size=12))
OUTS = st.one_of(st.none(), st.sampled_from(["src", "a/missing/../existing", "a/existing", "../outside", ".", "",
                                             "reports", "reports/user_folder", "reports/new", "new/deep/out",
                                             "link_to_src", "runs", "task.yaml", "..", "a/./existing/",
                                             "src/../a/existing", "OUTSIDE"]))


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(name=NAMES, out=OUTS, overwrite=st.booleans(), command=st.sampled_from(["solve", "check-polytope"]))
def test_no_name_or_out_makes_a_command_delete_or_change_a_user_file(tmp_path_factory, name, out, overwrite,
                                                                      command):
    top = tmp_path_factory.mktemp("sandbox")
    task = with_name(user_tree(top), name)
    here = os.getcwd()
    os.chdir(top / "work")
    try:
        Path("state.json").write_text(json.dumps(TINY_STATE))  # check-polytope's state: q = 0
        before = snapshot(top)
        args = [command, str(task)] + (["state.json"] if command == "check-polytope" else [])
        if out is not None:
            args += ["--out", str(top / "outside") if out == "OUTSIDE" else out]
        if overwrite:
            args.append("--overwrite")
        res = CliRunner().invoke(cli, ["-q", *args])
        assert res.exit_code in (0, 1, 2), (args, res.output, res.exception)
        assert "Traceback" not in res.output
        assert kept(before, snapshot(top)) == [], (args, res.output)
        assert not [p for p in (top / "work").rglob(".*") if ".old-" in p.name or ".tmp-" in p.name]
    finally:
        os.chdir(here)


# -- map workers die with the map ------------------------------------------------------------------

def _children(pid: int) -> list:
    try:
        return [int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_sigkill_of_the_map_takes_its_workers_with_it(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", "from wrenchplan.cli.main import main; main()", "-q", "map", str(TINY_TASK), "--vary",
                             "task.position.z=0.3:0.7:0.001", "--workers", "2", "--out", str(tmp_path / "m")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        workers = []
        while time.monotonic() < deadline and len(workers) < 2:
            time.sleep(0.2)
            workers = _children(proc.pid)
            assert proc.poll() is None, "the map ended before its workers started"
        assert len(workers) >= 2, workers
        while time.monotonic() < deadline and not list((tmp_path / "m" / "points").glob("*.json")):
            time.sleep(0.2)  # the workers are solving
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), [w for w in workers if _alive(w)]
    finally:
        for w in _children(proc.pid) + [proc.pid]:
            try:
                os.kill(w, signal.SIGKILL)
            except OSError:
                pass
