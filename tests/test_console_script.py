"""The ``ltlplan`` console script ends with 130 (SIGINT) and 143 (SIGTERM) as ``python -m
ltlplan`` does, also when the signal lands where CPython or a library makes it something else.

The script is written as pip writes it for ``[project.scripts]`` (pip's wrapper: ``from
ltlplan.cli import main; sys.exit(main())``, run as a file).  The signals come from a mission's
``entry_point`` plant, so they land at a known place inside the command:

- a plain SIGINT / SIGTERM to the process;
- a SIGINT that a library turns into another error (numpy does so during its import:
  ``ImportError: Importing the numpy C-extensions failed``): before, exit 2 or 3;
- a KeyboardInterrupt raised while C code runs Python source (``PyRun_String``, as the module
  set-up of Cython extensions does): it sets CPython's "unhandled KeyboardInterrupt" flag, after
  which ``python -m`` ends by killing itself with SIGINT (exit status -2) unless handled.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PLUGIN = '''
import ctypes, os, signal, time

def _wait():
    time.sleep(5)  # the signal arrives first
    raise AssertionError("no signal")

def plain_int(**params):
    os.kill(os.getpid(), signal.SIGINT)
    _wait()

def plain_term(**params):
    os.kill(os.getpid(), signal.SIGTERM)
    _wait()

def converted_int(**params):  # what numpy's import does with a Ctrl-C
    try:
        os.kill(os.getpid(), signal.SIGINT)
        _wait()
    except KeyboardInterrupt:
        raise ImportError("Importing the C-extensions failed") from None

def converted_term(**params):
    try:
        os.kill(os.getpid(), signal.SIGTERM)
        _wait()
    except SystemExit:
        raise ImportError("Importing the C-extensions failed") from None

def pyrun_int(**params):  # KeyboardInterrupt out of PyRun_String
    api = ctypes.pythonapi
    api.PyRun_String.restype = ctypes.py_object
    api.PyRun_String.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
    api.PyRun_String(b"raise KeyboardInterrupt", 257, {}, {})
'''

MISSION = """\
system: {{entry_point: "ltlplan_signal_plugin:{fn}", allow_python: true}}
initial_state: [1.0, -1.0]
trajectories:
  z1: {{type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}}
predicates:
  p1: {{track: z1, epsilon: 0.6}}
specification: {{cosafe: F p1}}
"""


def _entry_point() -> str:
    """``[project.scripts] ltlplan = "module:function"`` of pyproject.toml."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    section = text.split("[project.scripts]", 1)[1].split("\n[", 1)[0]
    line = next(ln for ln in section.splitlines() if ln.strip().startswith("ltlplan"))
    return line.split("=", 1)[1].strip().strip('"')


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    d = tmp_path_factory.mktemp("console")
    (d / "ltlplan_signal_plugin.py").write_text(PLUGIN, encoding="utf-8")
    module, func = _entry_point().split(":")
    script = d / "bin" / "ltlplan"
    script.parent.mkdir()
    script.write_text(textwrap.dedent(f"""\
        #!{sys.executable}
        # -*- coding: utf-8 -*-
        import re
        import sys
        from {module} import {func}
        if __name__ == '__main__':
            sys.argv[0] = re.sub(r'(-script\\.pyw|\\.exe)?$', '', sys.argv[0])
            sys.exit({func}())
        """), encoding="utf-8")
    script.chmod(0o755)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(d)])}
    env.pop("LTLPLAN_DEBUG", None)
    return d, script, env


@pytest.mark.parametrize("launcher, fn, code", [
    ("script", "plain_int", 130),
    ("script", "plain_term", 143),
    ("script", "converted_int", 130),
    ("script", "converted_term", 143),
    ("script", "pyrun_int", 130),
    ("-m", "converted_int", 130),
    ("-m", "pyrun_int", 130),
])
@pytest.mark.slow
def test_signals_end_the_command_with_their_exit_code(setup, launcher, fn, code):
    d, script, env = setup
    mission = d / f"{fn}.yaml"
    mission.write_text(MISSION.format(fn=fn), encoding="utf-8")
    cmd = [str(script)] if launcher == "script" else [sys.executable, "-m", "ltlplan"]
    p = subprocess.run(cmd + ["check", str(mission)], env=env, cwd=d, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == code, (p.returncode, p.stderr[-2000:])
    assert "Traceback" not in p.stderr and "internal error" not in p.stderr
    assert "error:" not in p.stderr  # not reported as bad input either
    if fn != "plain_term":  # a plain SIGTERM outside a run ends quietly
        assert ("interrupted" if code == 130 else "terminated by signal 15") in p.stderr


@pytest.mark.slow
def test_a_swallowed_interrupt_still_ends_with_130(setup):
    """Cython's module set-up drops an exception raised inside it (a Ctrl-C while scipy is
    imported was lost and ``check`` went on to exit 0): the signal arrived, so 130."""
    d, script, env = setup
    (d / "ltlplan_swallow_plugin.py").write_text(
        "import os, signal, time\n"
        "from ltlplan.systems.models import get_model\n"
        "def make(**params):\n"
        "    try:\n"
        "        os.kill(os.getpid(), signal.SIGINT)\n"
        "        time.sleep(5)\n"
        "    except KeyboardInterrupt:\n"
        "        pass  # what the extension's set-up does\n"
        "    return get_model('paper')\n", encoding="utf-8")
    mission = d / "swallow.yaml"
    mission.write_text(MISSION.format(fn="make").replace("ltlplan_signal_plugin", "ltlplan_swallow_plugin"),
                       encoding="utf-8")
    p = subprocess.run([str(script), "check", str(mission)], env=env, cwd=d, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 130, (p.returncode, p.stderr[-2000:])
    assert "interrupted" in p.stderr and "Traceback" not in p.stderr
