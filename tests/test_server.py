"""``wrenchplan serve`` and ``$WRENCHPLAN_SERVER``: a command run on the warm server gives
the same output, files and exit code as the same command run in a fresh process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from wrenchplan.cli.client import DELEGATED, SOCKET, command_of, delegate, server_folder
from wrenchplan.cli.main import cli

ROOT = Path(__file__).resolve().parents[1]
TINY_TASK = ROOT / "tests" / "data" / "tiny_task.yaml"
ENTRY = "import sys; from wrenchplan.cli.main import main; sys.argv[0] = 'wrenchplan'; main()"


def wrenchplan(args, server=None, cwd=ROOT, **kw):
    env = dict(os.environ)
    env.pop("WRENCHPLAN_SERVER", None)
    if server is not None:
        env["WRENCHPLAN_SERVER"] = str(server)
    return subprocess.run([sys.executable, "-c", ENTRY, *map(str, args)], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=300, **kw)


def start_server(folder: Path) -> subprocess.Popen:
    """``wrenchplan serve --folder folder`` in a subprocess, once its socket exists."""
    proc = subprocess.Popen([sys.executable, "-c", ENTRY, "serve", "--folder", str(folder)],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (folder / SOCKET).exists():
        assert proc.poll() is None, proc.stderr.read()
        assert time.time() < deadline, "server did not start"
        time.sleep(0.1)
    return proc


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("srv") / "s"
    proc = start_server(folder)
    yield folder
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 0
    assert not (folder / SOCKET).exists() and not (folder / "server.key").exists()


def _plan(folder: Path) -> dict:
    d = json.loads((folder / "solution.json").read_text())
    d.pop("timings")
    return d


def _no_times(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.startswith("time [s]"))


def test_server_solve_equals_a_fresh_process(server, tmp_path):
    local = wrenchplan(["solve", "tasks/bilateral_I.yaml", "--out", tmp_path / "local"])
    first = wrenchplan(["solve", "tasks/bilateral_I.yaml", "--out", tmp_path / "s1"], server=server)
    again = wrenchplan(["solve", TINY_TASK, "--out", tmp_path / "tiny"], server=server)
    second = wrenchplan(["solve", "tasks/bilateral_I.yaml", "--out", tmp_path / "s2"], server=server)
    assert local.returncode == first.returncode == second.returncode == 0, local.stderr + first.stderr
    assert again.returncode == 0
    assert "running here" not in first.stderr  # it did run on the server
    assert first.stderr == local.stderr == second.stderr  # progress lines, streamed back
    assert _no_times(first.stdout).replace("s1", "local") == _no_times(local.stdout)
    assert _plan(tmp_path / "s1") == _plan(tmp_path / "local") == _plan(tmp_path / "s2")
    for mesh in sorted((tmp_path / "local").glob("*.ply")):  # the meshes, to the byte
        assert (tmp_path / "s2" / mesh.name).read_bytes() == mesh.read_bytes()


def test_server_bad_input_and_relative_paths(server, tmp_path):
    (tmp_path / "broken.yaml").write_text("name: [unclosed\n")
    local = CliRunner().invoke(cli, ["solve", str(tmp_path / "broken.yaml")])
    remote = wrenchplan(["solve", "broken.yaml"], server=server, cwd=tmp_path)  # relative to the client
    assert remote.returncode == local.exit_code == 2
    assert remote.stderr.strip() == local.stderr.strip().replace(str(tmp_path / "broken.yaml"), "broken.yaml")
    assert "Traceback" not in remote.stderr and not (tmp_path / "reports").exists()
    # the environment and umask are the client's: the plan folder lands under its cwd
    ok = wrenchplan(["-q", "solve", TINY_TASK], server=server, cwd=tmp_path)
    assert ok.returncode == 0 and ok.stderr == "" and (tmp_path / "reports").is_dir()


def _simulating(server, out: Path) -> subprocess.Popen:
    """A served ``solve --verify`` client, returned once the server is in its 16 s simulation."""
    env = dict(os.environ, WRENCHPLAN_SERVER=str(server))
    proc = subprocess.Popen([sys.executable, "-c", ENTRY, "solve", "tasks/friction_I.yaml", "--out", str(out), "--verify"],
                            env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        if line.startswith("verify: simulating"):
            break
    return proc


def test_ctrl_c_on_the_client_stops_the_command_on_the_server(server, tmp_path):
    out = tmp_path / "plan"
    proc = _simulating(server, out)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert f"interrupted; written before the interrupt (complete): {out};" in err and "Traceback" not in err
    assert (out / "solution.json").exists() and not (out / "verify").exists()  # as a local Ctrl-C leaves it
    after = wrenchplan(["-q", "solve", TINY_TASK, "--out", tmp_path / "next"], server=server)
    assert after.returncode == 0, after.stderr  # the server serves on


def test_a_client_that_dies_stops_its_command(server, tmp_path):
    out = tmp_path / "plan"
    proc = _simulating(server, out)
    proc.kill()  # no chance to say anything: the server sees its connection end
    proc.wait()
    after = wrenchplan(["-q", "solve", TINY_TASK, "--out", tmp_path / "next"], server=server)
    assert after.returncode == 0, after.stderr  # served after the dead client's command stopped
    assert (out / "solution.json").exists() and not (out / "verify").exists()


def test_an_unsafe_folder_is_not_used(server, tmp_path, capsys):
    link = tmp_path / "link"
    link.symlink_to(server)
    assert delegate(["solve", "x.yaml"], environ=dict(os.environ, WRENCHPLAN_SERVER=str(link))) is None
    assert "not a safe server folder" in capsys.readouterr().err


def test_stale_absent_and_local_commands_run_here(server, tmp_path, capsys):
    env = dict(os.environ, WRENCHPLAN_SERVER=str(server))
    assert delegate(["solve", "x.yaml"], environ=env, fp="other code") is None
    assert "runs other wrenchplan code" in capsys.readouterr().err
    assert delegate(["solve", "x.yaml"], environ=dict(env, WRENCHPLAN_SERVER=str(tmp_path / "none"))) is None
    assert "no server at" in capsys.readouterr().err
    assert delegate(["map", "x.yaml"], environ=env) is None and delegate(["--version"], environ=env) is None
    assert delegate(["solve", "x.yaml"], environ=dict(env, WRENCHPLAN_SERVER="off")) is None
    assert capsys.readouterr().err == ""


def test_command_parsing_and_folder_values(tmp_path):
    assert command_of(["-q", "-vv", "--verbose", "solve", "t.yaml"]) == "solve"
    assert command_of(["--version"]) is None and command_of([]) is None
    assert {"solve", "verify", "check-polytope", "report"} <= DELEGATED and "map" not in DELEGATED
    assert server_folder(None) is None and server_folder("0") is None
    assert server_folder(str(tmp_path)) == tmp_path and server_folder("1") is not None


def test_serve_refuses_a_shared_or_busy_folder(server, tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o755)
    shared.chmod(0o755)
    res = CliRunner().invoke(cli, ["serve", "--folder", str(shared)])
    assert res.exit_code == 2 and "mode 0700" in res.output
    res = CliRunner().invoke(cli, ["serve", "--folder", str(server)])
    assert res.exit_code == 2 and "already runs there" in res.output
    (tmp_path / "a_file").write_text("")
    res = CliRunner().invoke(cli, ["serve", "--folder", str(tmp_path / "a_file" / "srv")])
    assert res.exit_code == 2 and "cannot make the server folder" in res.output and "Traceback" not in res.output
    deep = tmp_path / ("d" * 120)  # a socket path over AF_UNIX's 107 bytes
    res = CliRunner().invoke(cli, ["serve", "--folder", str(deep)])
    assert res.exit_code == 2 and "cannot listen there" in res.output and "--folder" in res.output
    assert not (deep / "server.key").exists()  # nothing left behind but the lock
