"""Start-up of ``vkc-up`` and ``import vkc_up`` in fresh processes: what they import, and that UP's
engine factory still finds our engines by name whichever of vkc_up and unified-planning comes first."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import vkc_up
import vkc_up.domains
from vkc_up.cli import build_parser, command_names

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("unified_planning", "unified_planning.engines", "ConfigSpace", "scipy", "pybullet", "numpy", "networkx")


def fresh(code: str) -> str:
    """Run ``code`` in a fresh interpreter on this checkout; its stdout."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT,
                          timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def loaded_after(statements: str) -> set[str]:
    """The heavy modules in ``sys.modules`` after ``statements`` ran in a fresh process."""
    out = fresh(f"import sys, json\n{statements}\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    return set(json.loads(out.splitlines()[-1]))


def test_help_imports_no_heavy_module():
    code = ("import contextlib, io\nfrom vkc_up.cli import main\nwith contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass")
    assert loaded_after(code) == set()


def test_import_vkc_up_imports_no_heavy_module():
    assert loaded_after("import vkc_up") == set()


def test_help_lists_every_command_with_its_help_line(capsys):
    with pytest.raises(SystemExit):
        build_parser(["--help"]).parse_args(["--help"])
    out = capsys.readouterr().out
    for name in command_names():
        module = __import__(f"vkc_up.commands.{name}", fromlist=["HELP"])
        assert name in out and module.HELP.split()[0] in out


def test_named_command_is_registered_in_full_and_without_argv_all_are():
    args = build_parser(["plan", "--task", "rearrange"]).parse_args(["plan", "--task", "rearrange", "--json"])
    assert args.json and callable(args.func)
    parser = build_parser()
    for argv in (["plan", "--task", "rearrange"], ["export", "--task", "drawer", "--out", "x"],
                 ["solve", "d.pddl", "p.pddl"], ["robot", "check", "panda"]):
        assert callable(parser.parse_args(argv).func)


def test_lazy_public_names_resolve_and_are_listed():
    for module in (vkc_up, vkc_up.domains):
        listed = dir(module)
        for name in module.__all__:
            assert name in listed
            assert getattr(module, name) is not None
    with pytest.raises(AttributeError):
        vkc_up.no_such_name  # noqa: B018


ONESHOT = """
from unified_planning.engines import PlanGenerationResultStatus as S
from unified_planning.shortcuts import OneshotPlanner, get_environment
env = get_environment()
env.credits_stream = None
problem = vkc_up.build_problem(vkc_up.get_task("rearrange", objects=2, seed=0), "vkc")
with OneshotPlanner(name="bfws") as planner:
    result = planner.solve(problem, timeout=60)
print(result.status == S.SOLVED_SATISFICING, len(result.plan.actions) > 0,
      all(n in env.factory.engines and n in env.factory.preference_list for n in ("iws", "siw", "bfws")))
"""


@pytest.mark.slow
@pytest.mark.parametrize("before", [
    "import vkc_up",  # UP not imported yet: the registration waits for UP's factory module
    "import unified_planning.shortcuts\nimport vkc_up",  # UP's factory module loaded, no environment yet
    "from unified_planning.shortcuts import get_environment\nget_environment()\nimport vkc_up",  # a live factory
])
def test_oneshot_planner_by_name_after_import_vkc_up(before):
    assert fresh(before + ONESHOT).split()[-3:] == ["True", "True", "True"]


@pytest.mark.slow
def test_a_new_environment_has_the_engines():
    out = fresh("import vkc_up\nfrom unified_planning.environment import Environment\n"
                "print(sorted(set(Environment().factory.engines) & {'iws', 'siw', 'bfws'}))")
    assert out.split("\n")[-2] == "['bfws', 'iws', 'siw']"


@pytest.mark.slow
def test_plan_from_a_fresh_import():
    out = fresh("import vkc_up\nres = vkc_up.plan('rearrange', objects=2, seed=0)\nprint(res.status, len(res.plan))")
    status, length = out.split()[-2:]
    assert status == "solved" and int(length) > 0


@pytest.mark.slow
@pytest.mark.parametrize("command", ["plan", "export"])
def test_plan_and_export_never_import_unified_planning(command, tmp_path):
    argv = [command, "--task", "rearrange", "--objects", "4"]
    argv += ["--out", str(tmp_path / "out")] if command == "export" else []
    code = ("import contextlib, io\nfrom vkc_up.cli import main\nwith contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main({argv!r}) == 0")
    # numpy: the task generator's random numbers
    assert loaded_after(code) - {"numpy"} == set()
