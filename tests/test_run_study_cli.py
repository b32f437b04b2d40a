"""``run-study`` as a translator: library keywords shown as its flags, Ctrl-C as one line."""

from __future__ import annotations

import argparse

import pytest

import studies.cli as cli
from geometry.commandline import cli_errors
from studies.paper import Budgets, PaperStudy
from studies.sim import SimOptions


def _options_of(parser: argparse.ArgumentParser) -> set[str]:
    """Every option string of a parser and its sub-commands."""
    out: set[str] = set()
    for action in parser._actions:
        out.update(action.option_strings)
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out |= _options_of(sub)
    return out


def test_every_mapped_flag_is_an_option():
    options = _options_of(cli.build_parser())
    flags = set(cli.FLAGS.values()) | set(cli.LOCATED.values())
    assert flags - {"arguments"} <= options


@pytest.mark.parametrize("make,line", [
    (lambda: SimOptions(dropout=1.0),
     "run-study: error: --dropout: expected a finite number >= 0 and < 1, found 1.0\n"),
    (lambda: Budgets(popsize=4),
     "run-study: error: --popsize: expected an integer >= 5, found 4\n"),
    (lambda: PaperStudy(trials=0),
     "run-study: error: --trials: expected an integer >= 1, found 0\n"),
])
def test_library_keywords_are_shown_as_flags(capsys, make, line):
    assert cli_errors(cli.PROG, flags=cli.FLAGS)(make)() == 2
    assert capsys.readouterr().err == line


def test_located_errors_keep_their_place(capsys):
    assert cli.main(["paper", "--weights", "sq,sq,sq,sq=11,1,1,1", "--out", "never"]) == 2
    err = capsys.readouterr().err
    assert err == ("run-study: error: --weights: sq,sq,sq,sq: expected four numbers in "
                   "[0, 10], found (11.0, 1.0, 1.0, 1.0)\n")


def test_interrupt_is_one_line_and_130(monkeypatch, capsys, tmp_path):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "load_plan", interrupted)
    status = cli.main(["simulate", "--plan", "p.yaml", "--emitter", "1,2",
                       "--out", str(tmp_path / "log.csv")])
    assert status == 130
    assert capsys.readouterr().err == "run-study: interrupted\n"
