"""Issue 20 ("never lose a user's file"), items found by a reliability sweep:

(6) a missing collision or visual mesh (relative, absolute, ``file://``, ``package://``) is bad
    input naming the URDF and the mesh, and nothing a native library prints reaches stdout;
(7) a numerical failure caused by an absurd task (a wrench far beyond every torque limit) is a
    negative verdict with its reason, not an internal error;
(8) every numeric option of ``modes`` (and ``verify``'s seed and gains) is validated;
(10) every usage error of every command is one line naming the option, exit code 2, also
    through ``cli.main`` as the warm server runs it.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli

from conftest import G_Z, ROBOTS, ROOT, TINY_STATE, TINY_TASK

TASK = yaml.safe_load(TINY_TASK.read_text())
ROBOT = yaml.safe_load((ROBOTS / "tiny.yaml").read_text())
MAST = ROBOTS / "mast_iiwa.yaml"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def one_line_error(res, *needles):
    """The output is exactly one line ``Error: ...`` holding every needle, exit code 2."""
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and "Usage:" not in res.output, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error:"), res.output
    for needle in needles:
        assert str(needle) in lines[0], f"{needle!r} not in: {lines[0]}"
    return lines[0]


# ----------------------------------------------------------------------------- (6) meshes
def tiny_with_mesh(tmp_path: Path, uri: str, package_dirs=(), kind: str = "collision", link: str = "l3") -> Path:
    """The tiny robot's URDF with a ``kind`` mesh ``uri`` on ``link``, its spec and the tiny task."""
    urdf = (ROBOTS / "tiny.urdf").read_text()
    mesh = f'<{kind}><geometry><mesh filename="{uri}"/></geometry></{kind}>'
    urdf = urdf.replace(f'<link name="{link}">', f'<link name="{link}">\n    {mesh}', 1)
    (tmp_path / "robot.urdf").write_text(urdf)
    spec = copy.deepcopy(ROBOT)
    spec.update(urdf="robot.urdf", package_dirs=[str(d) for d in package_dirs])
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(spec))
    task = copy.deepcopy(TASK)
    task["robot"] = str(tmp_path / "robot.yaml")
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task))
    return tmp_path / "task.yaml"


@pytest.mark.parametrize("form", ["relative", "absolute", "file_uri"])
def test_missing_mesh_names_the_urdf_and_the_mesh(tmp_path, form):
    missing = tmp_path / "nope" / "missing.stl"
    uri = {"relative": "meshes/missing.stl", "absolute": str(missing), "file_uri": f"file://{missing}"}[form]
    task = tiny_with_mesh(tmp_path, uri)
    out = tmp_path / "out"
    res = run("solve", task, "--out", out, "--json")
    one_line_error(res, tmp_path / "robot.urdf", "key 'link[l3].collision.mesh'", "missing.stl")
    assert not out.exists()


def test_missing_visual_mesh_too(tmp_path):
    task = tiny_with_mesh(tmp_path, "meshes/gone.stl", kind="visual")
    one_line_error(run("solve", task, "--out", tmp_path / "out"), tmp_path / "robot.urdf",
                   "link[l3].visual.mesh", "gone.stl")


def test_mesh_beside_the_urdf_but_not_in_a_package_folder_gets_a_hint(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "l3.stl").write_text("solid l3\nendsolid l3\n")
    task = tiny_with_mesh(tmp_path, "meshes/l3.stl")  # pinocchio looks relative paths up in package_dirs only
    line = one_line_error(run("solve", task, "--out", tmp_path / "out"), tmp_path / "robot.urdf", "l3.stl")
    assert f"add '{tmp_path}' to package_dirs" in line


def test_missing_package_mesh_names_package_dirs_and_the_urdf(tmp_path):
    task = tiny_with_mesh(tmp_path, "package://tinypkg/meshes/l3.stl", package_dirs=[tmp_path])
    one_line_error(run("solve", task, "--out", tmp_path / "out"), tmp_path / "robot.yaml", "key 'package_dirs'",
                   "package://tinypkg/meshes/l3.stl", tmp_path / "robot.urdf")


def test_unreadable_mesh_is_bad_input_not_a_plan_without_clearance(tmp_path):
    """A mesh file coal cannot read: exit 2 naming it (it was a FEASIBLE plan whose note said
    "Argument geometry_model should be a GeometryModel")."""
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "bad.stl").write_text("not a mesh\n")
    task = tiny_with_mesh(tmp_path, "meshes/bad.stl", package_dirs=[tmp_path])
    res = run("solve", task, "--out", tmp_path / "out", "--json")
    line = one_line_error(res, tmp_path / "robot.yaml", "key 'urdf'", "bad.stl")
    assert "GeometryModel" not in line
    assert not (tmp_path / "out").exists()


def test_native_output_never_reaches_stdout(tmp_path):
    """What C code writes to descriptor 1 inside the capture (pinocchio's ``Caught: Mesh ...``
    went there and broke ``solve --json``) stays off stdout and is logged at debug level."""
    script = textwrap.dedent("""
        import ctypes, json, logging, os, sys
        from wrenchplan.native import native_stdout
        logging.basicConfig(level=logging.DEBUG, stream=sys.stderr)
        print("before", flush=True)
        with native_stdout("test") as cap:
            os.write(1, b"raw write to fd 1\\n")
            ctypes.CDLL(None).printf(b"buffered C printf\\n")
        print(json.dumps({"captured": cap.text}))
    """)
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0] == "before" and len(lines) == 2, res.stdout
    assert json.loads(lines[1])["captured"] == "raw write to fd 1\nbuffered C printf\n"
    assert "raw write to fd 1" in res.stderr  # the debug log


def test_solve_json_stdout_is_json_with_meshes_loaded(tmp_path):
    """A robot whose collision meshes are loaded by pinocchio/coal: ``solve --json`` prints JSON
    only (in a fresh process: the native libraries write to the real descriptor 1)."""
    (tmp_path / "meshes").mkdir()
    import trimesh

    trimesh.creation.box(extents=(0.02, 0.02, 0.02)).export(tmp_path / "meshes" / "body.stl")
    task = tiny_with_mesh(tmp_path, "meshes/body.stl", package_dirs=[tmp_path], link="body")
    res = subprocess.run([sys.executable, "-c", "from wrenchplan.cli.main import cli; cli()", "-q", "solve",
                          str(task), "--out", str(tmp_path / "out"), "--json"],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode in (0, 1), res.stdout + res.stderr
    summary = json.loads(res.stdout)
    assert summary["verdict"]["clearance"]["ran"], summary["verdict"]["clearance"]


# ----------------------------------------------------------------------------- (7) absurd wrench
def test_absurd_wrench_is_infeasible_with_its_reason(tmp_path):
    """friction_I with a 1e9 N nominal wrench: S D S^T was singular at the optimised state (exit 3);
    now infeasible (exit 1), the plan written, the reason saying how far beyond the limits."""
    task = yaml.safe_load((ROOT / "tasks" / "friction_I.yaml").read_text())
    task["robot"] = str(ROBOTS / "dual_panda.yaml")
    task["wrench_set"]["nominal"] = [1e9, 0.0, 0.0]
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump(task))
    out = tmp_path / "out1e9"
    res = run("-q", "solve", path, "--out", out, "--json")
    assert res.exit_code == 1, res.output
    sol = json.loads((out / "solution.json").read_text())
    assert sol["verdict"]["status"] == "infeasible"
    assert "times its torque limit" in sol["infeasibility"]["message"], sol["infeasibility"]
    assert any("ill-conditioned" in r and "rejected anyway" in r for r in sol["verdict"]["reasons"])


def test_ill_conditioned_maps_at_a_rejected_state_give_a_verdict(tmp_path):
    """A state that violates a torque limit by 1e7 times and whose ``Kbar`` is ill-conditioned
    (cond 2e15): the verdict is infeasible (exit 1) with the reason; the same maps at a state
    without problems of its own are still refused (exit 2 naming K_a)."""
    task = copy.deepcopy(TASK)
    task["robot"] = str(ROBOTS / "tiny.yaml")
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task))
    bad = dict(TINY_STATE, K_a=[1e-12] * 6, tau_a=[-1e9, 0.0, G_Z, 10.0, 0.0, G_Z])
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(bad))
    res = run("check-polytope", tmp_path / "task.yaml", tmp_path / "bad.yaml", "--json")
    assert res.exit_code == 1, res.output
    verdict = json.loads(res.stdout)["verdict"]
    assert verdict["status"] == "infeasible"
    assert any("ill-conditioned" in r and "l_x is -1e+09, 1e+07 times its limit" in r for r in verdict["reasons"])
    ok = dict(TINY_STATE, K_a=[1e-12] * 6)
    (tmp_path / "ok.yaml").write_text(yaml.safe_dump(ok))
    one_line_error(run("check-polytope", tmp_path / "task.yaml", tmp_path / "ok.yaml"), "key 'K_a'", "singular")


# ----------------------------------------------------------------------------- (8) numeric options
@pytest.mark.parametrize("args,option", [
    (["--max-imus", "-1"], "--max-imus"),
    (["--max-imus", "0"], "--max-imus"),
    (["--imus", "0"], "--imus"),
    (["--modes", "0"], "--modes"),
    (["--seed", "-1"], "--seed"),
    (["--duration", "-1"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--validation-duration", "0.001"], "--validation-duration"),
    (["--closed-loop-duration", "inf"], "--closed-loop-duration"),
    (["--tilt-noise", "-0.1"], "--tilt-noise"),
    (["--rate-noise", "inf"], "--rate-noise"),
    (["--imus", "7"], "--imus"),     # 6 mast segments
    (["--modes", "13"], "--modes"),  # 12 flexible joints
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_modes_options_are_validated(tmp_path, args, option):
    out = tmp_path / "out"
    one_line_error(run("modes", MAST, "--out", out, *args), f"'{option}'")
    assert not out.exists()


@pytest.mark.parametrize("args,option", [
    (["--seed", "-1"], "--seed"),
    (["--support-stiffness", "inf"], "--support-stiffness"),
    (["--dt", "nan"], "--dt"),
    (["--ki", "inf"], "--ki"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_verify_numeric_options_are_validated(tmp_path, args, option):
    one_line_error(run("verify", tmp_path, "--samples", "2", *args), option)


# ----------------------------------------------------------------------------- (10) one line
def _usage_cases(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    task = tmp_path / "task.yaml"
    task.write_text(yaml.safe_dump(dict(TASK, robot=str(ROBOTS / "tiny.yaml"))))
    return [
        (["solve", tmp_path], "'TASK'"),                          # a directory
        (["solve", task, "--out", a_file], "'--out'"),            # a file where a folder is due
        (["solve"], "'TASK'"),                                    # missing argument
        (["solve", task, "--outt", "x"], "--outt"),               # unknown option
        (["solve", task, "--formats", "obj"], "--formats"),
        (["check-polytope", tmp_path, a_file], "TASK"),           # a folder with a state (raised by the command)
        (["verify", tmp_path, "--samples", "-1"], "'--samples'"),
        (["report"], "'DIRECTORY'"),
        (["robot", ROBOTS / "tiny.yaml", "--exaggerate", "0"], "'--exaggerate'"),
        (["map", task, "--workers", "0", "--vary", "x=1:2:1", "--out", tmp_path / "m"], "'--workers'"),
        (["simulate", tmp_path], "'SCENARIO'"),
        (["modes", MAST, "--duration", "-1"], "'--duration'"),   # raised by the command before
        (["modes", MAST, "--estimator", "kalman"], "'--estimator'"),
        (["serve", "--folder", a_file], "'--folder'"),
        (["--bogus"], "--bogus"),
        (["no-such-command"], "no-such-command"),
    ]


def test_every_usage_error_is_one_line(tmp_path):
    for args, needle in _usage_cases(tmp_path):
        res = run(*args)
        try:
            one_line_error(res, needle)
        except AssertionError as exc:
            raise AssertionError(f"{args}: {exc}") from None


def test_usage_error_is_one_line_through_cli_main_as_the_server_runs_it(tmp_path, capsys):
    """``wrenchplan serve`` runs ``cli.main(args=..., prog_name="wrenchplan", standalone_mode=True)``."""
    for args, option in ((["modes", str(MAST), "--duration", "-1"], "'--duration'"),
                         (["solve", str(tmp_path)], "'TASK'")):
        with pytest.raises(SystemExit) as info:
            cli.main(args=args, prog_name="wrenchplan", standalone_mode=True)
        assert info.value.code == 2
        captured = capsys.readouterr()
        lines = [ln for ln in (captured.out + captured.err).splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("Error:") and option in lines[0], lines


def test_bare_command_and_help_are_unchanged():
    res = run("solve", "--help")
    assert res.exit_code == 0 and res.output.startswith("Usage: ")
    res = run()
    assert "Commands:" in res.output  # the group's help, as click shows it
