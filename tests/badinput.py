"""The bad-input corpus: cases, how one runs, and the class of its outcome.

A case is an entry point (a console script of the project, by name) and its arguments, built
in a scratch folder (the bad files a case needs are written there). It runs in a forked child
of the test process (the project's modules are imported once, in the parent), with its
standard output and error in files, a memory limit and a wall-clock limit, and ends in one
of these classes:

- ``error``: a non-zero exit status, no traceback, and a last line of standard error that
  names what the case expects it to name (``Case.names``): the outcome every case wants;
- ``traceback``: an exception escaped the entry point (or ``Traceback`` was printed);
- ``hang``: still running at ``Case.timeout`` seconds (killed);
- ``accepted``: exit status 0, the bad input taken as if it made sense;
- ``unclear``: a non-zero status without a traceback, but the last line of standard error
  does not name what it should (or there is no such line).

``python tests/badinput.py`` runs the whole corpus and prints the count of each class (the
figures of the closing note); ``tests/test_bad_inputs.py`` runs it in the suite.

The corpus is the union of the ``CASES`` lists of the modules of ``tests/corpus/``: one
module per kind of input (plant, system, scenario, params, CLI arguments, bags, FE files,
...). A module builds its cases when imported, without touching the disk; a case's
``build(folder)`` writes what it needs and returns the argument list.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import io
import os
import pkgutil
import resource
import signal
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from launching import executable

CLASSES = ('error', 'traceback', 'hang', 'accepted', 'unclear')
MEMORY_LIMIT = 1536 * 2**20          # address space of a case's child [bytes]
EXIT_IN_CHILD_FAILURE = 121          # the harness itself failed in the child
WAITING_AT_ONCE = 4                  # cases of a program of their own run at once (run_all)
# imported once in the parent, so that each forked case does not import them again (about
# 0.45 s of CPU per apcs-launch --check case and 1 s per apcs-campaign case otherwise); the
# node cores (the apcs.cores entry points) are loaded too
PRELOADED = ('numpy', 'scipy.linalg', 'yaml', 'apcs_dynamics.core', 'apcs_bringup.check',
             'apcs_bringup.engine', 'apcs_campaign.run')


@dataclass(frozen=True)
class Case:
    """One bad input.

    Args:
        id: ``<kind>/<what>``, unique in the corpus (the pytest id).
        entry: the console script that gets it (``apcs-launch``, ``apcs-linear``, ...).
        build: ``build(folder) -> argv``: writes the case's files under ``folder`` (an empty
            folder of its own) and returns the arguments after the program's name.
        names: texts the error line must contain (the value, the key, the argument...).
        timeout: wall-clock limit [s]; past it the case is a hang.
        slow: run only behind the ``slow`` marker (the README's test command runs it too).
        env: environment variables set for the case (the child's, on top of the suite's).
        process: run the installed console script as its own program (the forked child
            execs it) instead of calling its function: for entry points that start rclpy,
            which must not run in a fork of a process that may have run DDS.
    """

    id: str
    entry: str
    build: Callable[[Path], list[str]]
    names: tuple[str, ...] = ()
    timeout: float = 30.0
    slow: bool = False
    env: dict[str, str] = field(default_factory=dict)
    process: bool = False


def case(id: str, entry: str, argv: list[str] | Callable[[Path], list[str]],
         *names: str, **options) -> Case:
    """A Case; ``argv`` a fixed list (no files to write) or a ``build`` function."""
    build = argv if callable(argv) else (lambda folder, argv=tuple(argv): list(argv))
    return Case(id, entry, build, tuple(names), **options)


@dataclass
class Outcome:
    case: Case
    kind: str                 # one of CLASSES
    status: int | None        # exit status (None: killed at the timeout)
    stdout: str
    stderr: str
    seconds: float

    @property
    def line(self) -> str:
        """The last non-empty line of standard error."""
        lines = [line for line in self.stderr.splitlines() if line.strip()]
        return lines[-1] if lines else ''

    def describe(self) -> str:
        return (f'{self.case.id}: {self.kind} (status {self.status}, {self.seconds:.1f} s)\n'
                f'  argv: {self.argv}\n  expected an error naming {list(self.case.names)}\n'
                f'  stderr: {self.stderr[-3000:]}\n  stdout: {self.stdout[-1000:]}')

    argv: list[str] = field(default_factory=list)


def entry_points() -> dict[str, Callable]:
    """console script name -> its function, for the project's distributions."""
    found = {}
    for point in importlib.metadata.entry_points(group='console_scripts'):
        if point.value.startswith('apcs_'):
            found[point.name] = point
    return found


def classify(case: Case, status: int | None, stdout: str, stderr: str) -> str:
    if status is None:
        return 'hang'
    if 'Traceback (most recent call last)' in stderr + stdout or status == EXIT_IN_CHILD_FAILURE:
        return 'traceback'
    if status == 0:
        return 'accepted'
    lines = [line for line in stderr.splitlines() if line.strip()]
    last = lines[-1] if lines else ''
    if not last or not all(name in last for name in case.names):
        return 'unclear'
    return 'error'


class Running:
    """A case's child, started; ``poll()`` gives its Outcome once it has ended (or was killed
    at its timeout)."""

    def __init__(self, case: Case, folder: Path, function: Callable):
        self.case, self.folder = case, folder
        folder.mkdir(parents=True, exist_ok=True)
        self.argv = case.build(folder)
        self.out, self.err = folder / '.stdout', folder / '.stderr'
        self.start = time.monotonic()
        program = str(executable(case.entry)) if case.process else None
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:                                      # the child: never returns
            _child(function, case, self.argv, folder, self.out, self.err, program)
        self.pid = pid

    def poll(self) -> Outcome | None:
        done, status = os.waitpid(self.pid, os.WNOHANG)
        elapsed = time.monotonic() - self.start
        if done == 0:
            if elapsed < self.case.timeout:
                return None
            _kill_group(self.pid)
            os.waitpid(self.pid, 0)
            code = None
        else:
            _kill_group(self.pid)                        # what it started and left behind
            code = os.waitstatus_to_exitcode(status)
            if code < 0:                                 # killed by a signal: not an exit
                code = 128 - code
        stdout = self.out.read_text(errors='replace')
        stderr = self.err.read_text(errors='replace')
        return Outcome(self.case, classify(self.case, code, stdout, stderr), code, stdout,
                       stderr, elapsed, self.argv)


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _child(function: Callable, case: Case, argv: list[str], folder: Path, out: Path,
           err: Path, program: str | None) -> None:
    code = EXIT_IN_CHILD_FAILURE
    try:
        os.setpgid(0, 0)                                 # its own group: killed as a whole
        for number, path in ((1, out), (2, err)):
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(fd, number)
            os.close(fd)
        sys.stdout = io.TextIOWrapper(os.fdopen(1, 'wb', buffering=0), write_through=True)
        sys.stderr = io.TextIOWrapper(os.fdopen(2, 'wb', buffering=0), write_through=True)
        sys.stdin = open(os.devnull)
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_DFL)
        os.environ.update(case.env)
        os.chdir(folder)
        sys.argv = [case.entry, *argv]
        if program is not None:                          # DDS maps more than the limit
            os.execv(program, [program, *argv])
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
        try:
            result = function(argv)
        except SystemExit as exc:                        # argparse, sys.exit in main
            result = exc.code
        if result is None:
            code = 0
        elif isinstance(result, int):
            code = result
        else:                                            # sys.exit('text'): Python prints it
            print(result, file=sys.stderr)
            code = 1
    except BaseException:                                # as the interpreter would show it
        traceback.print_exc()
        code = 1
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def load_corpus() -> list[Case]:
    """Every case of the modules of tests/corpus/ (ids checked unique)."""
    here = Path(__file__).resolve().parent
    if str(here) not in sys.path:
        sys.path.insert(0, str(here))
    import corpus
    cases: list[Case] = []
    for module in sorted(pkgutil.iter_modules(corpus.__path__), key=lambda m: m.name):
        cases += importlib.import_module(f'corpus.{module.name}').CASES
    ids = Counter(c.id for c in cases)
    doubled = [i for i, n in ids.items() if n > 1]
    if doubled:
        raise ValueError(f'corpus case ids used twice: {doubled}')
    return cases


def entry_function(name: str) -> Callable:
    """The function of console script ``name``, called as ``function(argv)``."""
    points = entry_points()
    if name not in points:
        raise KeyError(f'{name}: not a console script of the project ({sorted(points)})')
    function = points[name].load()
    if hasattr(function, 'target'):       # a cliargs.Command: its module loaded here, once
        function.load()
    return function


def run_all(cases: list[Case], root: Path, parallel: int = 2,
            report: Callable[[Outcome], None] | None = None) -> dict[str, Outcome]:
    """Run ``cases`` (at most ``parallel`` at once), each in ``root/<index>``; id -> Outcome."""
    functions = {name: entry_function(name) for name in {c.entry for c in cases}}
    for module in PRELOADED:
        importlib.import_module(module)
    for point in importlib.metadata.entry_points(group='apcs.cores'):
        point.load()
    # the cases of a program of their own (a node refusing its ROS arguments) mostly wait (its
    # /rosout linger): they start first, up to WAITING_AT_ONCE of them beside ``parallel`` others
    pending = sorted(enumerate(cases), key=lambda job: not job[1].process)
    running: list[Running] = []
    outcomes: dict[str, Outcome] = {}

    def room(item: Case) -> bool:
        waiting = sum(child.case.process for child in running)
        if item.process:
            return waiting < WAITING_AT_ONCE
        return len(running) - waiting < parallel
    while pending or running:
        while (start := next((k for k, (_, c) in enumerate(pending) if room(c)), None)) \
                is not None:
            index, item = pending.pop(start)
            try:
                running.append(Running(item, root / f'{index:04d}', functions[item.entry]))
            except Exception:     # the case's own build failed: that case fails, not the run
                outcomes[item.id] = Outcome(item, 'unclear', None, '',
                                            'the case could not be built:\n'
                                            + traceback.format_exc(), 0.0)
        for child in list(running):
            outcome = child.poll()
            if outcome is not None:
                running.remove(child)
                outcomes[child.case.id] = outcome
                if report is not None:
                    report(outcome)
        time.sleep(0.01)
    return outcomes


def main(argv: list[str] | None = None) -> int:
    """Run the corpus (``-k TEXT``: only the ids containing TEXT) and print the class counts."""
    import argparse
    parser = argparse.ArgumentParser(prog='tests/badinput.py', description=main.__doc__)
    parser.add_argument('-k', default='', help='only the case ids containing this text')
    parser.add_argument('-j', type=int, default=2, help='cases run at once')
    parser.add_argument('-v', action='store_true', help='describe every case not an error')
    args = parser.parse_args(argv)
    cases = [c for c in load_corpus() if args.k in c.id]
    with tempfile.TemporaryDirectory(prefix='apcs-corpus-') as root:
        outcomes = run_all(cases, Path(root), args.j)
    counts = Counter(o.kind for o in outcomes.values())
    kinds = Counter(c.id.split('/')[0] for c in cases)
    for outcome in outcomes.values():
        if outcome.kind != 'error':
            print(outcome.describe() if args.v else f'{outcome.case.id}: {outcome.kind}')
    print(f'{len(cases)} cases ({", ".join(f"{k} {n}" for k, n in sorted(kinds.items()))})')
    print('  '.join(f'{kind} {counts.get(kind, 0)}' for kind in CLASSES))
    return 0 if counts.get('error', 0) == len(cases) else 1


if __name__ == '__main__':
    sys.exit(main())
