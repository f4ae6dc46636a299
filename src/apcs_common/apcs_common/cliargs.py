"""Checks of command-line arguments, the one home every apcs command line uses.

Each check is an argparse ``type=`` function (or makes one), so a command states its rules in
its parser and a bad value ends as argparse ends: the usage, then one line
``PROG: error: argument --omega: ...`` (the last line of standard error) and exit status 2,
before anything runs. Output paths are checked the same way, so that a long computation never
ends in a failure to write.

- numbers: :func:`finite_float`, :func:`positive_float`, :func:`nonnegative_float`,
  :func:`float_in` (a range), :func:`positive_int`, :func:`nonnegative_int`, :func:`int_in`;
- text: :func:`non_empty`, :func:`ros_namespace`, :func:`topic_names` (ROS name rules);
- files read: :func:`existing_file` (a file, not a folder; ``package://<pkg>/<path>`` too),
  :func:`existing_path` (a file or a folder);
- outputs: :func:`output_file` (its folder exists and is writable, the extension one of
  those named), :func:`output_folder` (a folder, or one that can be made);
- :func:`entry_point`: Ctrl-C (KeyboardInterrupt) anywhere in a command gives one line
  ``PROG: interrupted`` and exit status 130, no traceback;
- :class:`Command`: what a console script calls (each package's ``commands`` module), which
  imports the command's module only with SIGINT blocked, so that Ctrl-C while NumPy or rclpy
  loads waits for a handler instead of raising inside their import.

This module imports only the standard library, so that a command's first import is cheap.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import math
import os
import signal
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

EXIT_INTERRUPTED = 130          # 128 + SIGINT, as a shell reports Ctrl-C
EXIT_CONFIGURATION = 2          # a refused environment, as a refused argument
SCHEME = 'package://'
#: the file types matplotlib writes (its format follows the extension)
PLOT_EXTENSIONS = ('.png', '.pdf', '.svg', '.svgz', '.eps', '.ps', '.jpg', '.jpeg', '.tif',
                   '.tiff', '.webp')
_Error = argparse.ArgumentTypeError


def _named(function: Callable, name: str) -> Callable:
    function.__name__ = name          # argparse names the type in "invalid <name> value"
    return function


# -- numbers ----------------------------------------------------------------------------------
def _number(text: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise _Error(f'{text!r} is not a number') from None
    if not math.isfinite(value):
        raise _Error(f'{text!r}: expected a finite number')
    return value


def finite_float(text: str) -> float:
    """A finite number (no nan, no inf, no overflow such as 1e999)."""
    return _number(text)


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = _number(text)
    if value <= 0:
        raise _Error(f'{text!r}: expected a number > 0')
    return value


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    value = _number(text)
    if value < 0:
        raise _Error(f'{text!r}: expected a number >= 0')
    return value


def float_in(low: float, high: float, *, low_open: bool = False, high_open: bool = False,
             unit: str = '') -> Callable[[str], float]:
    """A finite number in [low, high] (``low_open``/``high_open``: that end excluded)."""
    left, right = '(' if low_open else '[', ')' if high_open else ']'
    span = f'{left}{low:g}, {high:g}{right}' + (f' {unit}' if unit else '')

    def check(text: str) -> float:
        value = _number(text)
        if value < low or value > high or (low_open and value == low) or (
                high_open and value == high):
            raise _Error(f'{text!r}: expected a number in {span}')
        return value
    return _named(check, 'number')


def _integer(text: str) -> int:
    try:
        return int(text)
    except (TypeError, ValueError):
        raise _Error(f'{text!r} is not an integer') from None


def positive_int(text: str) -> int:
    """An integer > 0."""
    value = _integer(text)
    if value <= 0:
        raise _Error(f'{text!r}: expected an integer > 0')
    return value


def nonnegative_int(text: str) -> int:
    """An integer >= 0."""
    value = _integer(text)
    if value < 0:
        raise _Error(f'{text!r}: expected an integer >= 0')
    return value


def int_in(low: int, high: int) -> Callable[[str], int]:
    """An integer in [low, high]."""
    def check(text: str) -> int:
        value = _integer(text)
        if not low <= value <= high:
            raise _Error(f'{text!r}: expected an integer in [{low}, {high}]')
        return value
    return _named(check, 'integer')


# -- text -------------------------------------------------------------------------------------
def non_empty(text: str) -> str:
    """A text that is not empty nor only blanks."""
    if not text.strip():
        raise _Error(f'{text!r}: expected a non-empty text')
    return text


def ros_namespace(text: str) -> str:
    """A ROS namespace (absolute: ``/apcs``), by rmw's rules (``apcs_common.rosnames``)."""
    from .rosnames import namespace_problem
    problem = namespace_problem(text)
    if problem is not None:
        raise _Error(f'{text!r}: a ROS namespace that {problem}')
    return text


def topic_names(text: str) -> list[str]:
    """Comma-separated absolute ROS topic names (``/apcs/clock,/clock``), at least one."""
    from .rosnames import full_topic_problem
    topics = [t.strip() for t in text.split(',')]
    if not any(topics) or not all(topics):
        raise _Error(f'{text!r}: expected topic names separated by commas, none empty')
    for topic in topics:
        problem = full_topic_problem(topic)
        if problem is not None:
            raise _Error(f'{topic!r}: a topic name that {problem}')
    return topics


# -- files read -------------------------------------------------------------------------------
def _located(text: str) -> Path:
    if not text:
        raise _Error("'': expected a path")
    if text.startswith(SCHEME):
        from .errors import ConfigurationError
        from .resources import package_file
        try:
            return package_file(text)
        except ConfigurationError as exc:
            raise _Error(str(exc)) from None
    return Path(text).expanduser()


def _extension(path: Path, extensions: tuple[str, ...], text: str) -> None:
    if extensions and path.suffix.lower() not in extensions:
        raise _Error(f'{text}: expected a file name ending in {" or ".join(extensions)}')


def existing_file(*extensions: str) -> Callable[[str], Path]:
    """A file that exists and can be read (``package://<pkg>/<path>`` is located), not a
    folder; with ``extensions`` (e.g. ``'.yaml', '.yml'``) its name ends in one of them."""
    wanted = tuple(e.lower() for e in extensions)

    def check(text: str) -> Path:
        path = _located(text)
        if path.is_dir():
            raise _Error(f'{text}: is a directory, expected a file')
        if not path.exists():
            raise _Error(f'{text}: no such file')
        _extension(path, wanted, text)
        if not os.access(path, os.R_OK):
            raise _Error(f'{text}: cannot be read (permission denied)')
        return path
    return _named(check, 'file')


def existing_path(text: str) -> Path:
    """A file or a folder that exists (e.g. a bag, a folder or its .mcap file)."""
    path = _located(text)
    if not path.exists():
        raise _Error(f'{text}: no such file or folder')
    return path


# -- outputs ----------------------------------------------------------------------------------
def _writable_folder(folder: Path, text: str) -> None:
    """``folder`` exists as a folder in which a file can be made (a file is made and removed:
    permissions alone do not tell, e.g. /proc, a read-only mount, root's access)."""
    if not folder.is_dir():
        raise _Error(f'{text}: {folder} is not a folder')
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise _Error(f'{text}: cannot write in {folder} ({exc.strerror or exc})') from None


def _existing_ancestor(path: Path) -> Path:
    for parent in path.absolute().parents:
        if parent.exists():
            return parent
    return Path('/')


def output_file(*extensions: str, make_folders: bool = False) -> Callable[[str], Path]:
    """A file to write: not a folder, its name ends in one of ``extensions`` (if any are
    named), and its folder exists and takes a new file (with ``make_folders``: the folders
    missing are made by the command, so their nearest existing one must take a new folder)."""
    wanted = tuple(e.lower() for e in extensions)

    def check(text: str) -> Path:
        if not text:
            raise _Error("'': expected a file name")
        path = Path(text).expanduser()
        if path.is_dir() or text.endswith(os.sep):
            raise _Error(f'{text}: is a directory, expected a file name')
        _extension(path, wanted, text)
        parent = path.absolute().parent
        if path.exists():
            if not os.access(path, os.W_OK):
                raise _Error(f'{text}: cannot be written (permission denied)')
            return path
        if parent.exists() or not make_folders:
            if not parent.exists():
                raise _Error(f'{text}: folder {parent} does not exist')
            _writable_folder(parent, text)
        else:
            _writable_folder(_existing_ancestor(path), text)
        return path
    return _named(check, 'file')


def output_folder(text: str) -> Path:
    """A folder to write into: an existing folder that takes a new file, or one the command
    makes (with its parents) in the nearest existing folder, which must take a new folder."""
    if not text:
        raise _Error("'': expected a folder")
    path = Path(text).expanduser()
    if path.exists():
        _writable_folder(path, text)
    else:
        _writable_folder(_existing_ancestor(path), text)
    return path


def new_folder(text: str) -> Path:
    """A folder the command makes: it does not exist yet, its parent folder does and takes
    a new folder."""
    if not text:
        raise _Error("'': expected a folder")
    path = Path(text).expanduser()
    if path.exists():
        raise _Error(f'{text}: exists; expected a new folder')
    parent = path.absolute().parent
    if not parent.exists():
        raise _Error(f'{text}: folder {parent} does not exist')
    _writable_folder(parent, text)
    return path


def discard_output() -> None:
    """After a BrokenPipeError on standard output (its reader gone): what is still written
    there, and Python's flush at exit, go nowhere instead of raising a second error."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):        # no descriptor to replace: drop the stream
        sys.stdout = open(os.devnull, 'w')


# -- Ctrl-C -----------------------------------------------------------------------------------
def entry_point(prog: str) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Decorate a command's ``main(argv)``: Ctrl-C (SIGINT) at any moment, in its imports too,
    ends it with one line ``PROG: interrupted`` and exit status 130; a closed standard output
    (``| head``) ends it quietly with status 1.

    An interrupt inside the import of an extension module can surface as another exception
    (NumPy's C import turns it into an ImportError that no longer holds it), so the SIGINT
    itself is noted: any exception after one is the interrupt's."""
    def wrap(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def run(argv: list[str] | None = None) -> int:
            received: list[int] = []

            def on_interrupt(signum, frame):
                received.append(signum)
                signal.default_int_handler(signum, frame)      # raises KeyboardInterrupt
            try:
                previous = signal.signal(signal.SIGINT, on_interrupt)
            except ValueError:                   # not the main thread: Python's own handler
                previous = None
            try:
                if previous is not None:         # one held back by Command arrives here
                    signal.pthread_sigmask(signal.SIG_UNBLOCK, (signal.SIGINT,))
                return main(argv)
            except KeyboardInterrupt:
                print(f'{prog}: interrupted', file=sys.stderr, flush=True)
                return EXIT_INTERRUPTED
            except BrokenPipeError:
                discard_output()
                return 1
            except (ImportError, SystemError):   # an interrupt inside an extension's import
                if not received:
                    raise
                print(f'{prog}: interrupted', file=sys.stderr, flush=True)
                return EXIT_INTERRUPTED
            finally:
                if previous is not None:
                    signal.signal(signal.SIGINT, previous)
        return run
    return wrap


class Command:
    """The function of a console script (setup.py ``apcs-x = apcs_pkg.commands:x``, where
    ``x = Command('apcs_pkg.module:main')``): it imports the module of ``target``
    (``module:function``) when the script runs, with SIGINT blocked, so that Ctrl-C while the
    module's imports load (NumPy, rclpy: about a second) cannot raise inside them; the signal
    waits until a handler takes it:

    - a command runs under :func:`entry_point`'s guard, which unblocks SIGINT: an interrupt
      during the import ends it with one line ``PROG: interrupted`` and status 130;
    - a node (``node=True``: its ``main`` is the apcs runner's) is unblocked by the runner's
      ``StopSignals``, which takes the interrupt as a stop request: the node exits 0 before it
      spins, as a node of apcs-launch (started with SIGINT blocked) does. Its
      ``RMW_IMPLEMENTATION`` is checked before the import (``environment.check_rmw``: rcl
      would end the process at ``import rclpy``), one line and status 2.

    Args:
        target: ``module:function``, the command's ``main(argv)``.
        node: whether ``main`` is a node's (apcs_common.ros.runner).
    """

    def __init__(self, target: str, node: bool = False):
        self.target = target
        self.node = node

    def load(self) -> Callable[..., int]:
        """The command's ``main``, its module imported (with SIGINT as it is)."""
        module, _, name = self.target.partition(':')
        return getattr(importlib.import_module(module), name)

    def __call__(self, argv: list[str] | None = None) -> int:
        prog = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else self.target
        signal.pthread_sigmask(signal.SIG_BLOCK, (signal.SIGINT,))
        if self.node:
            from .environment import check_rmw
            from .errors import ConfigurationError
            try:
                check_rmw()
            except ConfigurationError as exc:
                print(f'[apcs] error: {exc}', file=sys.stderr, flush=True)
                return EXIT_CONFIGURATION
        main = self.load()
        if self.node:
            return main(argv)
        return entry_point(prog)(main)(argv)

    def __repr__(self) -> str:
        return f'Command({self.target!r}, node={self.node})'
