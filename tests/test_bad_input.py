"""Bad input to ``wrenchplan check-polytope``: exit code 2, ONE line ``Error: <file>: key '<key>':
...``, no traceback, and the --out directory is not created."""

from __future__ import annotations

import copy

import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli

from conftest import ROBOTS, TINY_STATE as STATE, TINY_TASK
TASK = yaml.safe_load(TINY_TASK.read_text())
TASK["robot"] = str(ROBOTS / "tiny.yaml")
ROBOT = yaml.safe_load((ROBOTS / "tiny.yaml").read_text())
ROBOT["urdf"] = str(ROBOTS / "tiny.urdf")


def _dump(path, data):
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data, encoding="utf-8")
    return path


class Files:
    """A task, robot spec and state in tmp_path, each editable before writing."""

    def __init__(self, tmp_path):
        self.dir = tmp_path
        self.task = copy.deepcopy(TASK)
        self.robot = copy.deepcopy(ROBOT)
        self.state = copy.deepcopy(STATE)
        self.raw = {}  # name -> raw text overriding the mapping

    def write(self):
        robot = self.dir / "robot.yaml"
        self.task["robot"] = str(robot)
        paths = {}
        for name, data in (("task", self.task), ("robot", self.robot), ("state", self.state)):
            paths[name] = _dump(self.dir / f"{name}.yaml", self.raw.get(name, data))
        return paths


def _set(d, dotted, value):
    keys = dotted.split(".")
    for k in keys[:-1]:
        d = d[k]
    if value is KeyError:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


# (id, which file is edited, edit, key expected in the message or None)
CASES = [
    ("malformed_yaml_task", "task", lambda f: f.raw.update(task="name: [unclosed\nrobot: x\n"), None),
    ("malformed_yaml_state", "state", lambda f: f.raw.update(state="q: {a: 1\n"), None),
    ("not_a_mapping", "state", lambda f: f.raw.update(state="- 1\n- 2\n"), None),
    ("unknown_key_top", "task", lambda f: _set(f.task, "colour", "red"), "colour"),
    ("unknown_key_nested", "task", lambda f: _set(f.task, "contact.beta", 1.0), "contact.beta"),
    ("unknown_key_robot", "robot", lambda f: _set(f.robot, "gravity", 9.81), "gravity"),
    ("unknown_key_state", "state", lambda f: _set(f.state, "dq", [0.0] * 7), "dq"),
    ("missing_key", "task", lambda f: _set(f.task, "task.position", KeyError), "task.position"),
    ("wrong_length_q", "state", lambda f: _set(f.state, "q", [0.0] * 6), "q"),
    ("wrong_length_f_c", "state", lambda f: _set(f.state, "f_c", [0.0] * 6), "f_c"),
    ("wrong_length_K_a", "state", lambda f: _set(f.state, "K_a", [1.0] * 5), "K_a"),
    ("wrong_length_position", "task", lambda f: _set(f.task, "task.position", [0.2, 0.0]), "task.position"),
    ("wrong_length_half_widths", "task", lambda f: _set(f.task, "wrench_set.half_widths", [5.0] * 4),
     "wrench_set.half_widths"),
    ("unknown_frame", "robot", lambda f: _set(f.robot, "support_frame", "l_palm"), "support_frame"),
    ("unknown_task_frame", "robot", lambda f: _set(f.robot, "task_frame", "tool"), "task_frame"),
    ("unknown_joint_actuated", "robot",
     lambda f: _set(f.robot, "actuated_joints", ["l_x", "l_y", "l_w", "r_x", "r_y", "r_z"]), "actuated_joints"),
    ("unknown_joint_limits", "robot", lambda f: _set(f.robot, "torque_limits", {"r_w": [-1.0, 1.0]}), "torque_limits"),
    ("unknown_joint_state", "state",
     lambda f: _set(f.state, "tau_a", {"l_x": 0, "l_y": 0, "l_z": 0, "r_x": 0, "r_y": 0, "r_w": 0}), "tau_a"),
    ("nan_nominal", "task", lambda f: _set(f.task, "wrench_set.nominal", [float("nan"), 0.0, 0.0]),
     "wrench_set.nominal"),
    ("nan_state_q", "state", lambda f: _set(f.state, "q", [0.0, float("nan")] + [0.0] * 5), "q"),
    ("inf_K_f", "robot", lambda f: _set(f.robot, "K_f", [float("inf")]), "K_f"),
    ("negative_mu", "task", lambda f: _set(f.task, "contact", {"type": "friction", "mu": -0.5}), "contact.mu"),
    ("negative_alpha", "task", lambda f: _set(f.task, "contact.alpha", -1.0), "contact.alpha"),
    ("unknown_contact_type", "task", lambda f: _set(f.task, "contact.type", "glue"), "contact.type"),
    ("empty_vertex_set", "task", lambda f: _set(f.task, "wrench_set", {"type": "vertices", "vertices": []}),
     "wrench_set"),
    ("empty_sample_set", "task", lambda f: _set(f.task, "wrench_set", {"type": "samples", "samples": []}),
     "wrench_set"),
    ("coplanar_vertex_set", "task", lambda f: _set(f.task, "wrench_set", {
        "type": "vertices", "vertices": [[5, 0, 0], [15, 0, 0], [10, 5, 0], [10, -5, 0], [12, 2, 0]]}),
     "wrench_set.vertices"),
    ("degenerate_simplex_set", "task", lambda f: _set(f.task, "wrench_set", {
        "type": "simplex", "nominal": [10, 0, 0], "deltas": [[5, 0, 0], [0, 5, 0]]}), "wrench_set.deltas"),
    ("coplanar_sample_set", "task", lambda f: _set(f.task, "wrench_set", {
        "type": "samples", "samples": [[5, 1, 1], [15, 1, 1], [10, 5, 1], [10, -5, 1]]}), "wrench_set.samples"),
    ("singular_Kbar", "state", lambda f: _set(f.state, "K_a", [0.0] * 6), "K_a"),
    ("unknown_coordinates", "task", lambda f: f.task.update(solver={"coordinates": "polar"}), "solver.coordinates"),
    ("negative_posture_weight", "task", lambda f: f.task.update(solver={"weights": {"posture": -1.0}}),
     "solver.weights.posture"),
]


def _check_one_line_error(res, path, key):
    text = res.output
    assert "Traceback" not in text
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 1, text
    line = lines[0]
    assert line.startswith("Error:"), line
    assert str(path) in line, f"file {path} not named in: {line}"
    if key is not None:
        assert f"key '{key}" in line, f"key {key!r} not named in: {line}"
    return line


@pytest.mark.parametrize("case,which,edit,key", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2(tmp_path, case, which, edit, key):
    files = Files(tmp_path)
    edit(files)
    paths = files.write()
    out = tmp_path / "out"
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"]), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert not isinstance(res.exception, Exception) or isinstance(res.exception, SystemExit), repr(res.exception)
    _check_one_line_error(res, paths[which], key)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".out")] == []


def test_valid_files_pass(tmp_path):
    """The unedited files of this module are fine (so each case above fails for its edit)."""
    paths = Files(tmp_path).write()
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"])])
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("which", ("task", "state"))
def test_missing_file(tmp_path, which):
    paths = Files(tmp_path).write()
    missing = tmp_path / f"no_such_{which}.yaml"
    args = {"task": paths["task"], "state": paths["state"], which: missing}
    out = tmp_path / "out"
    res = CliRunner().invoke(cli, ["check-polytope", str(args["task"]), str(args["state"]), "--out", str(out)])
    assert res.exit_code == 2, res.output
    line = _check_one_line_error(res, missing, None)
    assert "not found" in line
    assert not out.exists()


def test_missing_robot_spec_and_urdf(tmp_path):
    files = Files(tmp_path)
    files.robot["urdf"] = str(tmp_path / "nope.urdf")
    paths = files.write()
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"])])
    assert res.exit_code == 2
    line = _check_one_line_error(res, paths["robot"], "urdf")
    assert "nope.urdf" in line
    files = Files(tmp_path)
    paths = files.write()
    files.task["robot"] = str(tmp_path / "gone.yaml")
    _dump(paths["task"], files.task)
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"])])
    assert res.exit_code == 2
    _check_one_line_error(res, paths["task"], "robot")


def test_choices_are_listed(tmp_path):
    files = Files(tmp_path)
    files.robot["support_frame"] = "l_palm"
    paths = files.write()
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"])])
    line = _check_one_line_error(res, paths["robot"], "support_frame")
    assert "l_palm" in line and "l_hand" in line  # the valid frames are listed
    files = Files(tmp_path)
    files.task["contact"]["type"] = "glue"
    paths = files.write()
    res = CliRunner().invoke(cli, ["check-polytope", str(paths["task"]), str(paths["state"])])
    line = _check_one_line_error(res, paths["task"], "contact.type")
    assert "bilateral" in line and "friction" in line
