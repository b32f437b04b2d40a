"""What every command shares: its parser, its number checks and its error translation.

The three commands (``plan-routes``, ``localize-emitter``, ``run-study``) are thin
translators.  Library code raises :class:`~geometry.errors.InputError` naming its own
keyword (``InputError("DesignOptions", "refine", ...)``); a command maps those keywords to
its flags with :func:`cli_errors`, so the user reads ``plan-routes: --refine: expected ...``.

This module lives in ``geometry`` only because ``geometry`` is the one package every
command may import (the import rule leaves no other common home); it imports nothing
from the rest of ``geometry``.
"""

from __future__ import annotations

import argparse
import functools
import importlib.metadata
import signal
import sys
import threading
from pathlib import Path
from collections.abc import Callable, Mapping
from typing import Any, NoReturn

from .errors import InputError, describe, real_number

__all__ = [
    "COMMANDS_GROUP",
    "SigintDeferred",
    "cli_errors",
    "ignore_interrupts",
    "launch",
    "make_parser",
    "parse_int",
    "parse_number",
    "parse_numbers",
]


#: The entry-point group naming each command's ``main`` (``pyproject.toml``).
COMMANDS_GROUP = "emitter_patrol.commands"


class _OneLineParser(argparse.ArgumentParser):
    """argparse prints its usage plus the error; the command contract is one line."""

    def error(self, message: str) -> NoReturn:
        raise InputError(self.prog.split()[0], "arguments", "valid arguments (see --help)",
                         message)


def make_parser(prog: str, description: str, **kwargs: Any) -> argparse.ArgumentParser:
    """An ``argparse`` parser whose errors are :class:`InputError` (one line, exit 2).

    Sub-parsers made from it with ``add_subparsers(parser_class=type(parser))`` behave
    the same way.
    """
    return _OneLineParser(prog=prog, description=description, **kwargs)


def parse_number(flag: str, text: str, **bounds: Any) -> float:
    """A command-line number: ``text`` as a float, checked by
    :func:`~geometry.errors.real_number` (same keywords); the text itself is shown when it
    is rejected.

    Examples
    --------
    >>> parse_number("--speed", "0.5", low=0.0, strict=True)
    0.5
    >>> parse_number("--speed", "fast", low=0.0)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: --speed: expected a finite number >= 0, found 'fast'
    """
    try:
        value: Any = float(text)
    except (TypeError, ValueError):
        value = None  # not a number at all: rejected, shown as typed
    return real_number(flag, "", value, shown=text, **bounds)


def parse_numbers(flag: str, text: str, count: int, *, names: tuple[str, ...] | None = None,
                  **bounds: Any) -> tuple[float, ...]:
    """``count`` comma-separated numbers, each checked by :func:`parse_number`'s rule.

    The error names the item (``names[k]``, or ``[k]``) that is wrong.

    Examples
    --------
    >>> parse_numbers("--weights", "2,1,1,0.25", 4, low=0.0)
    (2.0, 1.0, 1.0, 0.25)
    """
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != count:
        raise InputError(flag, "", f"{count} comma-separated numbers", describe(text))
    out = []
    for k, part in enumerate(parts):
        try:
            value: Any = float(part)
        except ValueError:
            value = None
        field = names[k] if names else f"[{k}]"
        out.append(real_number(flag, field, value, shown=part, **bounds))
    return tuple(out)


def parse_int(flag: str, text: str, *, minimum: int | None = None,
              maximum: int | None = None) -> int:
    """A command-line integer (base 10) within ``[minimum, maximum]``.

    Examples
    --------
    >>> parse_int("--workers", "2", minimum=1)
    2
    >>> parse_int("--workers", "0", minimum=1)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: --workers: expected an integer >= 1, found '0'
    """
    words = "an integer"
    if minimum is not None:
        words += f" >= {minimum}"
    if maximum is not None:
        words += f" and <= {maximum}" if minimum is not None else f" <= {maximum}"
    try:
        value = int(str(text).strip(), 10)
    except (TypeError, ValueError):
        raise InputError(flag, "", words, describe(text)) from None
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise InputError(flag, "", words, describe(text))
    return value


def _as_flag(exc: InputError, flags: Mapping[str, str], prog: str) -> str:
    """The message of ``exc`` with a library keyword replaced by the command's flag.

    ``flags`` maps ``"Source.field"`` or a bare ``"field"`` to a flag such as
    ``"--refine"``; the qualified key wins.
    """
    key = f"{exc.source}.{exc.field}"
    flag = flags.get(key) or flags.get(exc.field) if exc.field else None
    if flag:
        return f"{flag}: expected {exc.expected}, found {exc.found}"
    if exc.field and exc.source == prog:
        # the parser's own errors: the line already starts with the command's name
        return f"{exc.field}: expected {exc.expected}, found {exc.found}"
    return str(exc)


def ignore_interrupts() -> None:
    """Make the calling (worker) process ignore Ctrl-C.

    Pass it as a process pool's ``initializer``: the terminal sends SIGINT to the whole
    process group, and the parent alone should answer it (one line, exit 130), not every
    worker with a traceback of its own.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def stop_workers(pool: Any) -> None:
    """Terminate a ``concurrent.futures.ProcessPoolExecutor``'s worker processes now.

    Ctrl-C or a failed task should not wait for the tasks still running.  Python 3.14 has
    ``terminate_workers``; before it, the pool's process table is the only way in.
    """
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.join(timeout=5.0)


class SigintDeferred:
    """Hold Ctrl-C back while worker processes start, from construction to :meth:`release`.

    SIGINT is ignored, so that processes spawned meanwhile start ignoring it (an ignored
    signal stays ignored across exec, and Python then installs no KeyboardInterrupt
    handler of its own), and blocked, so that the parent keeps a Ctrl-C pending (on Linux a
    blocked signal stays pending even while ignored): :meth:`release` restores the handler
    and the pending Ctrl-C raises KeyboardInterrupt there.  A no-op off the main thread.
    The Ctrl-C can still be lost where ``pthread_sigmask`` is missing, or where another
    thread of the process does not block SIGINT (a BLAS thread pool started before): the
    kernel may hand the signal to that thread, which then ignores it.
    """

    def __init__(self) -> None:
        self.active = threading.current_thread() is threading.main_thread()
        self.mask = self.active and hasattr(signal, "pthread_sigmask")
        if self.mask:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        self.previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if self.active else None

    def release(self) -> None:
        """Restore SIGINT (idempotent); a Ctrl-C held back meanwhile raises here."""
        if not self.active:
            return
        self.active = False
        signal.signal(signal.SIGINT, signal.SIG_DFL if self.previous is None else self.previous)
        if self.mask:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def cli_errors(prog: str, flags: Mapping[str, str] | None = None
               ) -> Callable[[Callable[..., int | None]], Callable[..., int]]:
    """Decorate a command's ``main`` so it ends the way the command contract says.

    - :class:`InputError` prints ``"<prog>: error: <message>"`` on stderr and returns 2, with
      library keywords translated to flags through ``flags`` (see :func:`_as_flag`);
    - Ctrl-C (``KeyboardInterrupt``), at any moment, prints ``"<prog>: interrupted"`` and
      returns 130;
    - anything else propagates: a bug, exit status 1 with its traceback.
    """
    table = dict(flags or {})

    def decorate(main: Callable[..., int | None]) -> Callable[..., int]:
        @functools.wraps(main)
        def wrapper(*args: Any, **kwargs: Any) -> int:
            try:
                status = main(*args, **kwargs)
            except InputError as exc:
                print(f"{prog}: error: {_as_flag(exc, table, prog)}", file=sys.stderr)
                return 2
            except KeyboardInterrupt:
                print(f"{prog}: interrupted", file=sys.stderr)
                return 130
            return 0 if status is None else int(status)

        return wrapper

    return decorate


def launch() -> int:
    """Start the command this process was started as (its console-script name).

    The commands' modules take seconds to import (numpy, scipy, shapely, cvxpy).  A Ctrl-C
    in that time would end in Python's traceback; loading the command here, inside the
    same handling as :func:`cli_errors`, makes it one line and exit status 130 at any
    moment after this small module is loaded.  The command's ``main`` is found by name in
    the :data:`COMMANDS_GROUP` entry points, so this base module names no other package.
    """
    prog = Path(sys.argv[0]).name.removesuffix(".exe")
    try:
        found = importlib.metadata.entry_points(group=COMMANDS_GROUP, name=prog)
        if not found:
            known = sorted(importlib.metadata.entry_points(group=COMMANDS_GROUP).names)
            print(f"{prog}: error: expected one of the commands {', '.join(known)}, found "
                  f"{prog!r}", file=sys.stderr)
            return 2
        main = next(iter(found)).load()
        return int(main())
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
