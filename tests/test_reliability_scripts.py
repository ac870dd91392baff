"""Part scripts that end, crash or hang the Python process are the script's failure, never success (issue 12).

Each case is a real script loaded by :func:`parasurf.app.scripts.load_parts` (which loads it in a
child process first, with a time limit), and by the installed console script, whose exit status
and one-line message are the user's view.
"""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from parasurf.app import scripts
from parasurf.errors import UserError

CONSOLE = Path(sys.executable).with_name("parasurf")

#: name -> (script text, words the one-line error must hold)
FATAL = {
    "os_exit0": ("import os\nos._exit(0)\n", ["ended the Python process itself", "exit status 0"]),
    "os_exit_in_parts": ("import os\nimport parasurf as ps\ndef parts():\n    os._exit(5)\n", ["exit status 5"]),
    "segfault": ("import ctypes\nctypes.string_at(0)\n", ["crashed the Python process", "SIGSEGV"]),
    "sys_exit": ("import sys\nsys.exit(3)\n", ["sys.exit(3)"]),
    "sys_exit0": ("import sys\nsys.exit(0)\n", ["sys.exit(0)"]),
    "sys_exit_in_parts": ("import sys\ndef parts():\n    sys.exit('bye')\n", ["parts() called sys.exit('bye')"]),
    "abort": ("import os\nos.abort()\n", ["crashed the Python process", "SIGABRT"]),
}


def _script(folder: Path, name: str, text: str) -> Path:
    path = folder / f"{name}.py"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("case", sorted(FATAL))
def test_fatal_script_is_a_one_line_user_error(tmp_path, case):
    text, words = FATAL[case]
    path = _script(tmp_path, case, text)
    with pytest.raises(UserError) as err:
        scripts.load_parts(path)
    message = str(err.value)
    assert "\n" not in message and str(path.resolve()) in message
    for w in words:
        assert w in message, message


def test_endless_loop_is_stopped_at_the_time_limit(tmp_path):
    path = _script(tmp_path, "spin", "while True:\n    pass\n")
    with pytest.raises(UserError, match=r"spin\.py: the script did not finish loading within 1 s"):
        scripts.load_parts(path, time_limit=1.0)


def test_endless_parts_function_is_stopped_too(tmp_path):
    path = _script(tmp_path, "spin_parts", "def parts():\n    while True:\n        pass\n")
    with pytest.raises(UserError, match="did not finish loading within 1 s"):
        scripts.load_parts(path, time_limit=1.0)


def test_the_script_that_fails_is_named_among_several(tmp_path):
    good = _script(tmp_path, "good", "import parasurf as ps\nPARTS = [ps.Part('a', ps.Sphere(1.0))]\n")
    bad = _script(tmp_path, "bad", "import os\nos._exit(0)\n")
    later = _script(tmp_path, "later", "import parasurf as ps\nPARTS = [ps.Part('b', ps.Sphere(1.0))]\n")
    with pytest.raises(UserError) as err:
        scripts.collect([good, bad, later])
    assert str(err.value).startswith(f"{bad.resolve()}: the script ended the Python process")


def test_a_good_script_loads_in_this_process_after_the_child(tmp_path):
    # The parts returned are this process's objects (a callable in a sweep would not survive pickling).
    path = _script(tmp_path, "fine", "import parasurf as ps\nPARTS = [ps.Part('fine', ps.Sphere(2.0))]\n")
    assert scripts.probe([path]) is True
    parts = scripts.load_parts(path)
    assert [p.name for p in parts] == ["fine"] and parts[0].surface.r == 2.0


def test_the_childs_output_is_not_shown(tmp_path, capfd):
    # The script runs twice (child, then here); its prints appear once, from here.
    path = _script(tmp_path, "chatty", "import parasurf as ps\nprint('said once')\n"
                   "PARTS = [ps.Part('chatty', ps.Sphere(1.0))]\n")
    scripts.load_parts(path)
    out, err = capfd.readouterr()
    assert out.count("said once") == 1 and "said once" not in err


@pytest.mark.parametrize("case, command", [("os_exit0", "check"), ("segfault", "build"), ("sys_exit", "check")])
def test_console_exit_status_is_2_with_one_line(tmp_path, case, command):
    text, words = FATAL[case]
    path = _script(tmp_path, case, text)
    args = [str(CONSOLE), command, str(path)] + (["-o", str(tmp_path / "out")] if command == "build" else [])
    res = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    assert lines[0].startswith("parasurf: error: ") and case in lines[0]
    for w in words:
        assert w in lines[0]
    assert res.stdout == "" and not (tmp_path / "out").exists()
