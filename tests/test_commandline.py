"""geometry.commandline: the commands' parser, number checks, error translation and launch."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from geometry.commandline import (SigintDeferred, cli_errors, make_parser, parse_int,
                                  parse_number, parse_numbers)
from geometry.errors import InputError


def test_parse_number_checks_and_shows_the_text():
    assert parse_number("--x", "2.5", low=0.0) == pytest.approx(2.5, abs=0.0)
    with pytest.raises(InputError, match="--x.*'loud'"):
        parse_number("--x", "loud")


def test_parse_numbers_names_the_wrong_item():
    assert parse_numbers("--w", "1,2", 2, low=0.0) == pytest.approx((1.0, 2.0), abs=0.0)
    with pytest.raises(InputError) as info:
        parse_numbers("--w", "1,-2", 2, names=("w1", "w2"), low=0.0)
    assert info.value.source == "--w" and info.value.field == "w2"
    with pytest.raises(InputError, match="2 comma-separated numbers"):
        parse_numbers("--w", "1,2,3", 2)


def test_parse_int_bounds():
    assert parse_int("--n", "7", minimum=1, maximum=7) == 7
    for bad in ("0", "8", "2.5", "x"):
        with pytest.raises(InputError, match="--n: expected an integer >= 1 and <= 7"):
            parse_int("--n", bad, minimum=1, maximum=7)


def test_parser_errors_are_one_line_naming_the_command_once(capsys):
    parser = make_parser("tool", "a tool")
    parser.add_argument("--mode", choices=["a", "b"])
    main = cli_errors("tool")(lambda: parser.parse_args(["--mode", "c"]))
    assert main() == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("tool: error: arguments: expected ")
    assert "tool: error: tool" not in err


def test_wrapper_passes_status_and_leaves_bugs_alone():
    assert cli_errors("cmd")(lambda: None)() == 0
    assert cli_errors("cmd")(lambda: 3)() == 3

    def bug():
        raise RuntimeError("a bug, not bad input")

    with pytest.raises(RuntimeError):
        cli_errors("cmd")(bug)()


def test_library_keywords_become_the_commands_flags(capsys):
    def main():
        raise InputError("DesignOptions", "refine", "one of casadi, none", "'x'")

    assert cli_errors("plan-routes", {"DesignOptions.refine": "--refine"})(main)() == 2
    err = capsys.readouterr().err
    assert err == "plan-routes: error: --refine: expected one of casadi, none, found 'x'\n"
    # an unmapped keyword is printed as the library said it
    assert cli_errors("plan-routes", {"other": "--other"})(main)() == 2
    assert capsys.readouterr().err.startswith("plan-routes: error: DesignOptions: refine: ")


def test_interrupt_is_one_line_and_130(capsys):
    def main():
        raise KeyboardInterrupt

    assert cli_errors("run-study")(main)() == 130
    assert capsys.readouterr().err == "run-study: interrupted\n"


def _script(name: str) -> Path:
    return Path(sys.executable).parent / name


@pytest.mark.slow
@pytest.mark.skipif(not _script("plan-routes").exists(), reason="console scripts not installed")
def test_ctrl_c_while_a_command_loads_is_one_line_and_130(tmp_path):
    """SIGINT to the whole process group, as a terminal sends it, 1.5 s after the start:
    plan-routes is then still importing numpy, scipy, shapely and the toolkit (about 4 s on
    an idle 2-core machine), which is where Python's own traceback used to come out.
    tests/test_plan_routes.py interrupts it later, while its workers start and search."""
    proc = subprocess.Popen([str(_script("plan-routes")), "--workers", "2", "--out",
                             str(tmp_path / "out")], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(1.5)
    os.killpg(proc.pid, signal.SIGINT)
    _out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err == "plan-routes: interrupted\n"
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(not _script("plan-routes").exists(), reason="console scripts not installed")
def test_launch_refuses_a_name_that_is_no_command(tmp_path):
    alias = tmp_path / "no-such-command"
    alias.write_text(_script("plan-routes").read_text())
    alias.chmod(0o755)
    proc = subprocess.run([str(alias)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.startswith("no-such-command: error: expected one of the commands ")
    assert "plan-routes" in proc.stderr


HELD_BACK = """
import os, signal, time
from geometry.commandline import SigintDeferred
guard = SigintDeferred()
os.kill(os.getpid(), signal.SIGINT)  # held back: pending, not raised
time.sleep(0.05)
try:
    guard.release()
except KeyboardInterrupt:
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    guard.release()  # a second release does nothing
    print("raised at release")
"""


def test_a_ctrl_c_held_back_raises_at_release():
    # In a process of one thread: a thread that does not block SIGINT (OpenBLAS's, say)
    # would take the signal while it is ignored, and it would be lost (see SigintDeferred).
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", HELD_BACK], capture_output=True, text=True,
                          timeout=60, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "raised at release\n"
