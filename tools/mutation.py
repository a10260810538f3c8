"""Mutation testing of the numerical core with mutmut (issue 27): do the tests catch wrong code?

    python tools/mutation.py                         # every module of CORE (hours on 1 core)
    python tools/mutation.py --modules statics/feasibility.py,verdict --children 2
    python tools/mutation.py --modules verdict --rerun   # only the survivors, with today's tests

mutmut changes one operator, constant or argument at a time (``+`` -> ``-``, ``<`` -> ``<=``,
``axis=1`` -> ``axis=None``, a dropped argument...) and runs the tests that reach the changed
function (it records which tests call which function once, first). A mutant the tests do
not notice *survives*. Each module runs in its own scratch copy of the tracked files
(``--workdir``/<module>), whose ``pyproject.toml`` gets a generated ``[tool.mutmut]``
section: mutate only that module, run only its unit tests (:data:`CORE`: whole solves,
subprocesses, servers and browsers are too slow to run once per mutant, and a wrong line
should be caught by a test of its own module).

mutmut 3.3.1 leaves decorated functions and decorated classes alone (it would have to copy
them for its trampolines): the methods of the frozen dataclasses (``Verdict.status``,
``VertexResponse.tau_a``, ``StiffnessMaps``...) and every ``@property`` are not mutated, so a
module made of dataclasses scores on its plain functions only (``statics/response.py`` has
none: no mutant). mutmut 3.10 mutates the methods of decorated classes but needs click >= 8.4.2
(the project pins 8.4.0); properties stay out of every mutmut.

Survivors that cannot be killed, because the mutant computes the same thing (an *equivalent*
mutant), are listed with the reason in ``tools/mutation_equivalents.yaml`` (matched by the
mutated function and the changed line). The score is ``killed / (mutants - equivalent)`` per
module and overall; ``bench/results/mutation.{json,md}`` hold it with every survivor's diff.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
EQUIVALENTS = ROOT / "tools" / "mutation_equivalents.yaml"
MARK = ".wrenchplan-mutation"  # the file that marks a --workdir folder as this tool's own

# the numerical core of issue 27 and, per module, the unit tests meant to catch a wrong line in
# it (fast ones: every mutant that survives runs all of them; whole solves, subprocesses,
# servers and browsers are too slow to run once per mutant)
CORE = {
    "model.py": ("test_model_exact.py", "test_model.py", "test_stiffness.py", "test_robot_spec.py"),
    "statics/stiffness.py": ("test_stiffness_exact.py", "test_stiffness.py", "test_solve_speed_paths.py"),
    "statics/analysis.py": ("test_analysis_exact.py", "test_tiny_hand.py", "test_solve_speed_paths.py",
                            "test_verdict.py", "test_pipe_6d.py"),
    "statics/response.py": ("test_solve_speed_paths.py", "test_tiny_hand.py", "test_stiffness.py"),
    "statics/feasibility.py": ("test_small_core_exact.py", "test_boundaries.py", "test_tiny_hand.py",
                               "test_verdict.py", "test_solve_speed_paths.py"),
    "verdict": ("test_small_core_exact.py", "test_verdict.py", "test_verdict_records.py", "test_boundaries.py"),
    "contacts": ("test_contacts_exact.py", "test_contacts.py", "test_wrench_space.py", "test_tiny_hand.py"),
    "statics/polytope.py": ("test_polytope_exact.py", "test_polytope_properties.py", "test_wrench_space.py",
                            "test_pycapacity.py"),
    "statics/wrench_space.py": ("test_wrench_space_exact.py", "test_wrench_space.py", "test_polytope_properties.py",
                                "test_pycapacity.py"),
    "solve/restoration.py": ("test_restoration_exact.py", "test_boundaries.py", "test_solve.py", "test_bounds.py",
                             "test_warm_start.py", "test_solve_speed_paths.py"),
    "solve/config_problem.py": ("test_config_problem_exact.py", "test_config_problem.py", "test_surface_kinds.py"),
    "collision/model.py": ("test_collision_exact.py", "test_collision.py", "test_collision_plans.py"),
    "mast/decomposition.py": ("test_small_core_exact.py", "test_mast_decomposition.py"),
}


def module_files(modules) -> list:
    out = []
    for m in modules:
        p = ROOT / "wrenchplan" / m
        out += sorted(str(f.relative_to(ROOT)) for f in p.rglob("*.py")) if p.is_dir() else [f"wrenchplan/{m}"]
    missing = [f for f in out if not (ROOT / f).is_file()]
    if missing:
        raise SystemExit(f"no such module: {', '.join(missing)}")
    return out


def _toml_list(key: str, items) -> str:
    """One ``key = ["a", "b"]`` line of the generated ``[tool.mutmut]`` section."""
    return f"{key} = [" + ", ".join(json.dumps(i) for i in items) + "]"


def prepare(workdir: Path, targets: list, tests: list) -> None:
    """A scratch copy of the tracked files with the generated ``[tool.mutmut]`` section. An
    existing ``workdir`` is replaced only when this tool wrote it (its :data:`MARK` file)."""
    if workdir.exists() or workdir.is_symlink():
        if workdir.is_symlink() or not (workdir / MARK).is_file():
            raise SystemExit(f"{workdir} exists and was not written by tools/mutation.py: choose another --workdir")
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    (workdir / MARK).write_text("a scratch copy of wrenchplan written by tools/mutation.py\n")
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split("\n")
    for f in filter(None, files):
        src, dst = ROOT / f, workdir / f
        if src.is_file():
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    others = sorted(str(p.relative_to(workdir)) for p in (workdir / "wrenchplan").rglob("*.py")
                    if str(p.relative_to(workdir)) not in targets)
    py = workdir / "pyproject.toml"
    text = py.read_text()
    text = text.split("[tool.mutmut]")[0].rstrip() + "\n\n[tool.mutmut]\n"
    text += 'paths_to_mutate = ["wrenchplan/"]\n'
    text += _toml_list("do_not_mutate", others) + "\n"
    text += _toml_list("tests_dir", tests) + "\n"
    text += 'also_copy = ["tests", "robots", "tasks", "scenarios", "examples", "bench", "docs"]\n'
    py.write_text(text)


def refresh(workdir: Path, targets: list, tests: list) -> None:
    """Bring an earlier run's ``workdir`` up to today's tests (the files under ``tests/`` and the
    module's test list of :data:`CORE`), so that :func:`main` ``--rerun`` tests only the
    mutants that survived it: a killed mutant stays killed when tests are added, so the
    score of a rerun equals that of a fresh run with the same tests."""
    if not (workdir / MARK).is_file():
        raise SystemExit(f"{workdir} holds no run of tools/mutation.py: run without --rerun first")
    changed = [t for t in targets if (ROOT / t).read_bytes() != (workdir / t).read_bytes()]
    if changed:
        raise SystemExit(f"{', '.join(changed)} changed since the run in {workdir}: its mutants are others now; "
                         "run without --rerun")
    shutil.copytree(ROOT / "tests", workdir / "tests", dirs_exist_ok=True)
    shutil.copytree(ROOT / "wrenchplan", workdir / "wrenchplan", dirs_exist_ok=True)  # the code the tests import
    # which tests reach which function is recorded again: an edited test may reach more of them
    (workdir / "mutants" / "mutmut-stats.json").unlink(missing_ok=True)
    py = workdir / "pyproject.toml"
    lines = [_toml_list("tests_dir", tests) if line.startswith("tests_dir = ") else line
             for line in py.read_text().splitlines()]
    py.write_text("\n".join(lines) + "\n")


KILLED_BEFORE = "killed-before.json"  # in a --workdir: the mutants killed by the runs before a --rerun


def _killed_before(workdir: Path, now: dict) -> None:
    """Remember the killed mutants before a ``--rerun``: mutmut marks the mutants it is not
    asked to test again as "not checked"."""
    path = workdir / KILLED_BEFORE
    earlier = set(json.loads(path.read_text())) if path.is_file() else set()
    path.write_text(json.dumps(sorted(earlier | {n for n, status in now.items() if status == "killed"})))


def statuses(workdir: Path) -> dict:
    """``{mutant: status}`` of the last run in ``workdir``; a mutant killed before a rerun is
    killed (tests were only added since)."""
    out = subprocess.run(["mutmut", "results", "--all", "true"], cwd=workdir, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        m = re.match(r"\s*(\S+): (.+)$", line)
        if m:
            res[m.group(1)] = m.group(2).strip()
    path = workdir / KILLED_BEFORE
    for name in json.loads(path.read_text()) if path.is_file() else ():
        if name in res:
            res[name] = "killed"
    return res


_DIFFS = r"""
import contextlib, io, json, sys
import mutmut.__main__ as mm
mm.ensure_config_loaded()
from difflib import unified_diff
import libcst as cst
out, modules = {}, {}
for name in json.load(sys.stdin):
    path = mm.find_mutant(name).path
    if path not in modules:  # one parse per file, not per mutant
        modules[path] = mm.read_mutants_module(path)
    orig = cst.Module([mm.read_original_function(modules[path], name)]).code.strip()
    mutant = cst.Module([mm.read_mutant_function(modules[path], name)]).code.strip()
    out[name] = "\n".join(unified_diff(orig.split("\n"), mutant.split("\n"), lineterm=""))
print(json.dumps(out))
"""


def diffs_of(workdir: Path, names: list) -> dict:
    """The changed line of each mutant, ``{name: {"from": ..., "to": ...}}`` (stripped; what
    ``mutmut show`` prints, read in one process)."""
    if not names:
        return {}
    done = subprocess.run([sys.executable, "-c", _DIFFS], cwd=workdir, input=json.dumps(names), capture_output=True,
                          text=True, check=True)
    out = {}
    for name, diff in json.loads(done.stdout).items():
        lines = diff.splitlines()
        minus = [line[1:].strip() for line in lines if line.startswith("-") and not line.startswith("---")]
        plus = [line[1:].strip() for line in lines if line.startswith("+") and not line.startswith("+++")]
        out[name] = {"from": " / ".join(minus), "to": " / ".join(plus)}
    return out


def function_of(name: str) -> tuple:
    """``wrenchplan.a.b.x_func__mutmut_3`` -> (``wrenchplan/a/b.py``, ``func``); a package's
    own module is its ``__init__.py``; a method ``xǁClassǁmethod`` is ``Class.method``."""
    mod, _, rest = name.rpartition(".")
    func = re.sub(r"__mutmut_\d+$", "", rest)
    func = func[2:] if func.startswith("x_") else func.replace("ǁ", ".").lstrip("x").lstrip(".")
    path = mod.replace(".", "/")
    return (path + ".py" if (ROOT / (path + ".py")).is_file() else path + "/__init__.py"), func


def load_equivalents() -> list:
    if not EQUIVALENTS.is_file():
        return []
    return yaml.safe_load(EQUIVALENTS.read_text()) or []


def is_equivalent(entry: dict, module: str, func: str, diff: dict) -> bool:
    return (entry["module"] == module and entry["function"] == func and entry["from"] == diff["from"]
            and entry["to"] == diff["to"])


def summarize(workdir: Path, targets: list, seconds: float) -> dict:
    st = statuses(workdir)
    equivalents = load_equivalents()
    per = {t: {"mutants": 0, "killed": 0, "survived": 0, "equivalent": 0, "other": 0} for t in targets}
    survivors = []
    diffs = diffs_of(workdir, [n for n, status in st.items() if status != "killed" and function_of(n)[0] in per])
    for name, status in sorted(st.items()):
        module, func = function_of(name)
        if module not in per:
            continue
        row = per[module]
        row["mutants"] += 1
        if status == "killed":
            row["killed"] += 1
            continue
        diff = diffs[name]
        eq = next((e for e in equivalents if is_equivalent(e, module, func, diff)), None)
        if eq is not None:
            row["equivalent"] += 1
            continue
        row["survived" if status == "survived" else "other"] += 1
        survivors.append({"mutant": name, "status": status, "module": module, "function": func, **diff})
    for row in per.values():
        live = row["mutants"] - row["equivalent"]
        row["score"] = row["killed"] / live if live else None
    total = {k: sum(r[k] for r in per.values()) for k in ("mutants", "killed", "survived", "equivalent", "other")}
    live = total["mutants"] - total["equivalent"]
    total["score"] = total["killed"] / live if live else None
    return {"date": datetime.date.today().isoformat(), "seconds": seconds, "tool": "mutmut " + _mutmut_version(),
            "modules": per, "total": total, "survivors": survivors,
            "git_head": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                       text=True).stdout.strip()}


def merge(parts: list, seconds: float) -> dict:
    """One result of several module runs."""
    res = dict(parts[0], seconds=seconds, modules={}, survivors=[])
    for p in parts:
        res["modules"].update(p["modules"])
        res["survivors"] += p["survivors"]
    keys = ("mutants", "killed", "survived", "equivalent", "other")
    res["total"] = {k: sum(r[k] for r in res["modules"].values()) for k in keys}
    live = res["total"]["mutants"] - res["total"]["equivalent"]
    res["total"]["score"] = res["total"]["killed"] / live if live else None
    return res


def _mutmut_version() -> str:
    return subprocess.run(["mutmut", "--version"], capture_output=True, text=True).stdout.split()[-1]


def markdown(res: dict) -> str:
    """The summary: the table of ``bench/doc_tables.py`` (the one BENCHMARKS.md renders), then
    every survivor's changed line."""
    sys.path.insert(0, str(ROOT / "bench"))
    from doc_tables import mutation

    lines = [f"### Mutation score of the numerical core ({res['date']}, {res['tool']})", "", mutation(res)]
    if res["survivors"]:
        lines += ["", "Survivors (function: line before -> after):", ""]
        lines += [f"- `{s['module']}` `{s['function']}` ({s['status']}): `{s['from']}` -> `{s['to']}`"
                  for s in res["survivors"][:200]]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modules", default=",".join(CORE), help="comma-separated keys of CORE (paths under wrenchplan/)")
    ap.add_argument("--workdir", default="/tmp/wrenchplan-mutation")
    ap.add_argument("--children", type=int, default=1, help="parallel mutant runs")
    ap.add_argument("--out", default=str(RESULTS / "mutation.json"))
    ap.add_argument("--summarize-only", action="store_true", help="read the results of the last run in --workdir")
    ap.add_argument("--rerun", action="store_true",
                    help="test again only the mutants that survived the last run in --workdir, with today's tests")
    args = ap.parse_args(argv)
    if shutil.which("mutmut") is None:
        raise SystemExit("mutmut is not installed: pip install -e '.[mutation]'")
    modules = [m.strip() for m in args.modules.split(",") if m.strip()]
    unknown = [m for m in modules if m not in CORE]
    if unknown:
        raise SystemExit(f"not a core module: {', '.join(unknown)} (choices: {', '.join(CORE)})")
    t0 = time.perf_counter()
    parts = []
    for m in modules:
        targets = module_files([m])
        workdir = Path(args.workdir) / m.replace("/", "_").replace(".py", "")
        tests = [f"tests/{t}" for t in CORE[m]]
        env = dict(os.environ, PYTHONPATH="")
        if args.rerun:
            refresh(workdir, targets, tests)
            before = statuses(workdir)
            _killed_before(workdir, before)
            again = [name for name, status in before.items() if status != "killed"]
            if again:
                subprocess.run(["mutmut", "run", "--max-children", str(args.children), *again], cwd=workdir, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        elif not args.summarize_only:
            prepare(workdir, targets, tests)
            subprocess.run(["mutmut", "run", "--max-children", str(args.children)], cwd=workdir, env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        parts.append(summarize(workdir, targets, 0.0))
        print(f"{m}: {parts[-1]['total']}", file=sys.stderr)
    res = merge(parts, None if args.summarize_only else time.perf_counter() - t0)  # [s] of the mutmut runs
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=1))
    md = markdown(res)
    out.with_suffix(".md").write_text(md + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
