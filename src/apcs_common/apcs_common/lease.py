"""ROS domain ids leased per host, so that two runs on one host never share a domain.

A lease is an exclusive ``flock`` on ``<folder>/<netns>/<id>.lock`` (``APCS_LEASE_DIR``,
default ``/tmp/apcs-domain-leases``; one sub-folder per network namespace, since a domain is
shared only over a network), held for as long as the run's launcher lives; the kernel drops it
when the process ends, however it ends, so a stale file never blocks an id. Taking a lease also
checks that the id's first discovery ports are free on loopback (Fast DDS: 7400 + 250 id +
10 + 2 p, the unicast metatraffic ports of the domain's first participants p = 0..3): a run
that did not take a lease (started by hand, or by a launcher already killed while its nodes
live on) still keeps its id from being handed out. What a lease cannot see (another host, a
tool that joins later) the dynamics finds before t = 0 (``apcs_common.ros.foreign``).

``lease(None)`` picks a free id (from ``first`` on, in an order that differs between processes,
so that concurrent launchers do not all try the same id first); ``lease(n)`` takes n or
refuses it, saying who holds it.

An id leased by an ancestor of the process (the test suite's ``tests/launching.py``
``domain_id()``, a user's script that took ``lease()`` and starts ``apcs-launch --domain-id
n``) is handed down to ONE of its descendants: ``lease(n)`` there takes the id's second lock,
``<id>.run.lock``, so two runs started with the same id by one parent are refused as two
runs of unrelated parents are.
"""

from __future__ import annotations

import errno
import fcntl
import os
import socket
from collections.abc import Sequence
from pathlib import Path

from .errors import ConfigurationError

DOMAIN_IDS = range(0, 233)            # what ROS 2 allows with the default port mapping
AUTO = range(150, 200)                # apcs-launch's own ids
# the test suite's (tests/launching.py); not 42, scripts/env.sh's id for nodes run by hand
TESTS = tuple(i for i in (*range(30, 150), *range(200, 233)) if i != 42)
PORT_BASE, DOMAIN_GAIN, UNICAST_OFFSET = 7400, 250, 10


PARTICIPANTS_CHECKED = 4


def lease_folder() -> Path:
    try:
        network = str(os.stat('/proc/self/ns/net').st_ino)
    except OSError:
        network = 'host'
    return Path(os.environ.get('APCS_LEASE_DIR', '/tmp/apcs-domain-leases')) / network


def discovery_port(domain_id: int, participant: int = 0) -> int:
    return PORT_BASE + DOMAIN_GAIN * domain_id + UNICAST_OFFSET + 2 * participant


def port_in_use(domain_id: int) -> bool:
    """Whether something on this host already binds one of the domain's first participants'
    discovery ports."""
    for participant in range(PARTICIPANTS_CHECKED):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind(('127.0.0.1', discovery_port(domain_id, participant)))
            except OSError as exc:
                if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                    return True
                raise
    return False


class DomainLease:
    """A held domain id; ``release()`` (or the end of the process) gives it back."""

    def __init__(self, domain_id: int, handle):
        self.domain_id = domain_id
        self._handle = handle

    def release(self) -> None:
        if self._handle is not None:
            try:
                fcntl.flock(self._handle, fcntl.LOCK_UN)
            finally:
                self._handle.close()
                self._handle = None

    def __enter__(self) -> DomainLease:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def ancestors() -> set[int]:
    """The process ids of this process's parent, its parent's parent, ... (from /proc)."""
    found = {os.getppid()}
    pid = os.getpid()
    for _ in range(64):
        try:
            with open(f'/proc/{pid}/stat', encoding='ascii', errors='replace') as stat:
                fields = stat.read().rpartition(')')[2].split()
        except OSError:
            break
        pid = int(fields[1]) if len(fields) > 1 and fields[1].isdigit() else 0
        if pid <= 1:
            break
        found.add(pid)
    return found


def lock_holder(path: Path, written: str) -> int | None:
    """The pid of the process whose ``flock`` holds ``path``, from the kernel's /proc/locks
    (exact, where ``written``, the pid in the file, may be a previous holder's: a new holder
    writes its own just after it locks); ``written`` if /proc/locks cannot be read; None: not
    known."""
    try:
        info = os.stat(path)
        with open('/proc/locks', encoding='ascii', errors='replace') as locks:
            lines = locks.read().splitlines()
    except OSError:
        return int(written) if written.isdigit() else None
    where = f'{os.major(info.st_dev):02x}:{os.minor(info.st_dev):02x}:{info.st_ino}'
    for line in lines:
        fields = line.split()
        if len(fields) >= 6 and fields[1] == 'FLOCK' and fields[5] == where \
                and fields[4].isdigit():
            return int(fields[4])
    return None


def _shared_folder() -> Path:
    """The lease folder, made if need be as /tmp is (every user writes, sticky), since every
    user's runs share the host's domains."""
    folder = lease_folder()
    try:
        for part in (folder.parent, folder):
            if not part.is_dir():
                part.mkdir(parents=True, exist_ok=True)
                if part.stat().st_uid == os.getuid():
                    os.chmod(part, 0o1777)
    except OSError as exc:
        raise ConfigurationError(f'domain-id leases: cannot make {folder}: '
                                 f'{exc.strerror or exc}; set APCS_LEASE_DIR to a folder '
                                 'every user of this host can write') from None
    return folder


def _try(domain_id: int, suffix: str = 'lock'):
    """The open, locked file of ``domain_id``, or the pid that holds it (a string)."""
    path = _shared_folder() / f'{domain_id}.{suffix}'
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:            # a file another user made without write access for us
        return f'unknown: {path} cannot be opened ({exc.strerror or exc})'
    if os.fstat(fd).st_uid == os.getuid():
        os.fchmod(fd, 0o666)          # whatever the umask: another user may lock it later
    handle = os.fdopen(fd, 'r+', encoding='utf-8')
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.seek(0)
        holder = handle.read().strip() or 'unknown'
        handle.close()
        return holder
    handle.seek(0)
    handle.truncate()
    handle.write(f'{os.getpid()}\n')
    handle.flush()
    return handle


def _check_range(domain_id) -> None:
    if isinstance(domain_id, bool) or not isinstance(domain_id, int) \
            or domain_id not in DOMAIN_IDS:
        raise ConfigurationError(f'domain id {domain_id!r}: expected an integer 0-232')


def join(domain_id: int) -> DomainLease | None:
    """For a part of a run (``apcs-launch --only``) given the id its other parts use: the id's
    lease if no run holds it yet, so that the first part to start keeps another run of this
    host off the id for the whole run (its ports are not checked: another part may bind them
    already); None if it is held, by the run's other part, which holds it for both. (A lease
    does not say which run holds it: a part given another run's id joins that run's domain,
    and the dynamics' look at its domain before t = 0 refuses the mix.)

    Raises:
        ConfigurationError: the id is out of range.
    """
    _check_range(domain_id)
    found = _try(domain_id)
    return None if isinstance(found, str) else DomainLease(domain_id, found)


def lease(domain_id: int | None = None, candidates: Sequence[int] = AUTO) -> DomainLease:
    """Take ``domain_id``, or the first free id of ``candidates`` (starting at an offset from
    the pid). An id that an ancestor of this process leased is taken from it (its run lock),
    once.

    Raises:
        ConfigurationError: the id is out of range, leased by another run (naming its pid),
            handed down to another run already, or in use by a run that holds no lease; or
            every candidate is taken.
    """
    if domain_id is not None:
        _check_range(domain_id)
        found = _try(domain_id)
        if isinstance(found, str):
            holder = lock_holder(lease_folder() / f'{domain_id}.lock', found)
            if holder is None or holder not in ancestors():
                raise ConfigurationError(
                    f'domain id {domain_id} is leased by another run on this host (pid '
                    f'{holder or found}); choose another or leave it out')
            found = _try(domain_id, 'run.lock')             # handed down: to one run
            if isinstance(found, str):
                raise ConfigurationError(
                    f'domain id {domain_id}, leased by pid {holder} (a parent process of this '
                    f'run), is used by another of its runs (pid {found}); give each run its '
                    'own id or leave --domain-id out')
        if port_in_use(domain_id):
            found.close()
            raise ConfigurationError(f'domain id {domain_id} is in use on this host (its '
                                     f'discovery port {discovery_port(domain_id)} is bound) by '
                                     'a run that holds no lease; choose another')
        return DomainLease(domain_id, found)
    ids = list(candidates)
    start = os.getpid() % len(ids)
    for domain in ids[start:] + ids[:start]:
        found = _try(domain)
        if isinstance(found, str):
            continue
        if port_in_use(domain):
            found.close()
            continue
        return DomainLease(domain, found)
    raise ConfigurationError(f'no free ROS domain id on this host among {ids[0]}-{ids[-1]}: '
                             'every one is leased or in use')
