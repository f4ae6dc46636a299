"""The lock-step rule (docs/LOCKSTEP.md), independent of ROS: its one home.

Times are integer nanoseconds. :class:`TickGate` is the rule of section 3 for a node with a
period and inputs: it collects messages by stamp and releases each tick, in order, once every
input has its message for that tick. :class:`InputSchedule` and :class:`DynamicsGate` are the
dynamics' side (sections 4-8): which inputs are due when, first message wins, validation with
the last valid value held, observers and the progress window, wall-clock timeouts with hold or
stop, the end time and real-time pacing. They take messages and the current wall time as
arguments and return what to do (``apcs_common.core`` items), so every rule is tested without
processes or real timeouts (tests/test_lockstep_rules.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

from .errors import ApcsError, ConfigurationError, LockstepError

NS_PER_S = 1_000_000_000
MAX_TIME_S = 2**31 - 1       # builtin_interfaces/Time holds int32 seconds: the last stamp


class Diagnostic(NamedTuple):
    """An item (``apcs_common.core``): one status for ``/diagnostics``, its status name
    '<node>: <name>', stamped with the simulation time of the event it reports."""

    t_ns: int
    level: str                              # 'OK', 'WARN', 'ERROR'
    name: str
    message: str
    values: Mapping[str, Any] | None = None
    log: bool = True                        # also log ``message`` at the level


class Log(NamedTuple):
    """An item: one line of the node's log, level 'OK' (info), 'WARN' or 'ERROR'."""

    level: str
    text: str


def seconds_to_ns(seconds: float, name: str = 'time') -> int:
    """Seconds to integer nanoseconds, refusing what is not a number, NaN, infinities,
    negative values and times beyond ``MAX_TIME_S`` (the last a stamp holds)."""
    if (isinstance(seconds, bool) or not isinstance(seconds, (int, float))
            or not math.isfinite(seconds) or not 0 <= seconds <= MAX_TIME_S):
        raise ConfigurationError(f'{name} = {seconds!r}: expected a finite time >= 0 and <= '
                                 f'{MAX_TIME_S} s (the last time a stamp holds, int32 seconds)')
    return int(round(seconds * NS_PER_S))


def period_ns(seconds: float, step_ns: int | None = None, name: str = 'period') -> int:
    """A positive period in nanoseconds; if ``step_ns`` is given it must divide the period."""
    value = seconds_to_ns(seconds, name)
    if value <= 0:
        raise ConfigurationError(f'{name} = {seconds!r}: expected a period > 0 s (at least '
                                 '1 ns)')
    if step_ns is not None and value % step_ns:
        raise ConfigurationError(f'{name} = {seconds!r}: expected a multiple of the step '
                                 f'{step_ns / NS_PER_S!r} s')
    return value


def is_tick(t_ns: int, period: int) -> bool:
    return t_ns % period == 0


def format_time(t_ns: int) -> str:
    return f'{t_ns / NS_PER_S:.6f} s'


class TickGate:
    """Releases the ticks of a periodic node once all their inputs have arrived.

    Args:
        inputs: names of the input topics.
        period: the node's period [ns]; every input's publisher ticks on a grid that divides it.
        start: first tick [ns].
    """

    MAX_PENDING = 10_000     # ticks waiting for a missing input before it is an error

    def __init__(self, inputs: Sequence[str], period: int, start: int = 0):
        if not inputs:
            raise ConfigurationError('a tick gate needs at least one input')
        self.inputs = tuple(inputs)
        self.period = period
        self.next_tick = start
        self._pending: dict[int, dict[str, Any]] = {}

    def add(self, topic: str, stamp: int, value: Any) -> list[tuple[int, dict[str, Any]]]:
        """Record ``value`` of ``topic`` stamped ``stamp``; return the ticks now complete,
        in order, each with its inputs by topic. Stamps off the node's grid are not waited for
        and are dropped; stamps already answered are ignored; a second message with a stamp
        already received on that topic is ignored (the first one counts, whatever the timing).

        Raises:
            LockstepError: when MAX_PENDING ticks wait for an input that never comes.
        """
        if topic not in self.inputs:
            raise LockstepError(f'{topic!r} is not an input of this node ({list(self.inputs)})')
        if stamp < self.next_tick or stamp % self.period:
            return []
        if stamp == self.next_tick and len(self.inputs) == 1 and not self._pending:
            self.next_tick += self.period        # one input, in order: the usual case
            return [(stamp, {topic: value})]
        self._pending.setdefault(stamp, {}).setdefault(topic, value)
        if len(self._pending) > self.MAX_PENDING:
            raise LockstepError(f'{len(self._pending)} ticks wait for {self.missing()} since '
                                f'{format_time(self.next_tick)}')
        ready = []
        while True:
            values = self._pending.get(self.next_tick)
            if values is None or len(values) < len(self.inputs):
                break
            del self._pending[self.next_tick]
            ready.append((self.next_tick, values))
            self.next_tick += self.period
        return ready

    def missing(self) -> list[str]:
        """Inputs not yet received for the next tick."""
        have = self._pending.get(self.next_tick, {})
        return [name for name in self.inputs if name not in have]


# -- the dynamics' side (docs/LOCKSTEP.md sections 4-8) ----------------------------------------
EXIT_STOPPED = 3
EXIT_INCOMPLETE = 4     # end_time reached, but an input stayed lost or a progress topic dropped
EXIT_REFUSED = 2         # foreign participants in the run's domain: refused before t = 0 left
MODES = ('lockstep', 'realtime')
ON_TIMEOUT = ('hold', 'stop')


@dataclass
class RequiredInput:
    topic: str
    period: int                      # [ns]
    pending: dict[int, Any] = field(default_factory=dict)   # stamp -> message
    waiting_since: float | None = None                       # wall time [s]
    lost: bool = False


class InputSchedule:
    """Required inputs of the dynamics and their due messages (section 4.1, 5)."""

    def __init__(self, inputs: Sequence[RequiredInput]):
        self.inputs = {inp.topic: inp for inp in inputs}
        self._all = tuple(self.inputs.values())
        self._periods = tuple(inp.period for inp in self._all)

    def due(self, t_ns: int) -> list[RequiredInput]:
        return [inp for inp in self._all if t_ns % inp.period == 0]

    def offer(self, topic: str, stamp: int, message: Any, t_ns: int) -> str | None:
        """Store a message; returns a problem description if it breaks the rule."""
        inp = self.inputs[topic]
        if stamp % inp.period:
            return (f'stamp {format_time(stamp)} is not on the {inp.period * 1e-9:g} s tick '
                    'grid of this input')
        if stamp < t_ns:
            return None          # older than the step being integrated: history, ignored
        inp.pending.setdefault(stamp, message)     # a second message with this stamp: ignored
        inp.lost = False
        return None

    def missing(self, t_ns: int) -> list[RequiredInput]:
        """Due inputs whose message stamped t has not arrived (lost inputs are not waited for)."""
        return [inp for inp in self._all if not t_ns % inp.period and not inp.lost
                and t_ns not in inp.pending]

    def take(self, t_ns: int) -> dict[str, Any]:
        """The messages stamped t of the due inputs, removed from the store."""
        taken = {}
        for inp in self._all:
            if t_ns % inp.period:
                continue
            pending = inp.pending
            if t_ns in pending:
                taken[inp.topic] = pending.pop(t_ns)
            inp.waiting_since = None
            if pending:
                for stamp in [s for s in pending if s < t_ns]:
                    del pending[stamp]
        return taken

    def overdue(self, t_ns: int, now: float, timeout: float) -> list[RequiredInput]:
        """Missing inputs that have waited longer than ``timeout`` wall seconds (the wait
        starts at the first call that finds the input missing)."""
        late = []
        for inp in self.missing(t_ns):
            if inp.waiting_since is None:
                inp.waiting_since = now
            elif now - inp.waiting_since > timeout:
                late.append(inp)
        return late

    def waiting_since(self, t_ns: int) -> list[float]:
        return [inp.waiting_since for inp in self.missing(t_ns) if inp.waiting_since is not None]

    def next_due(self, t_ns: int) -> int:
        """The first time after t at which some required input is due (math.inf if none)."""
        first = math.inf
        for period in self._periods:
            due = (t_ns // period + 1) * period
            if due < first:
                first = due
        return first


class SteppedPlant(Protocol):
    """What :class:`DynamicsGate` drives: a plant that advances in whole steps with its inputs
    held (``apcs_dynamics.core`` implements it)."""

    t_ns: int
    step_ns: int

    def apply(self, topic: str, message: Any) -> None:
        """Validate and apply one command; raise ValueError (naming the value) to reject it."""

    def advance(self, steps: int) -> None:
        """Integrate ``steps`` steps; raise ApcsError if the model cannot go on."""

    def outputs(self, names: Sequence[str]) -> list[tuple[str, bytes]]:
        """The messages of the named outputs ('clock' and truth names) at t_ns."""

    def digest(self) -> str:
        """A digest of the state (the run's fingerprint in the 'finished' status)."""


@dataclass(frozen=True)
class DynamicsConfig:
    """The dynamics' lock-step parameters, in integer nanoseconds and wall seconds."""

    inputs: tuple[tuple[str, int], ...]           # (topic, period [ns]) of required inputs
    output_periods: Mapping[str, int]             # output name -> period [ns], publish order
    end_ns: int | float = math.inf
    mode: str = 'lockstep'
    realtime_factor: float = 1.0
    input_timeout: float = 5.0
    startup_timeout: float = 60.0
    on_timeout: str = 'hold'
    observers: tuple[str, ...] = ()               # wait_for_nodes
    run_nodes: tuple[str, ...] = ()               # the run's nodes (full names), for admit
    progress_topics: tuple[str, ...] = ()
    progress_window_ns: int = 500_000_000
    namespace: str = '/'

    def __post_init__(self):
        if self.mode not in MODES:
            raise ConfigurationError(f'mode {self.mode!r} unknown; expected one of {MODES}')
        if self.on_timeout not in ON_TIMEOUT:
            raise ConfigurationError(f'on_timeout {self.on_timeout!r}; expected one of '
                                     f'{ON_TIMEOUT}')
        for name, value in (('input_timeout', self.input_timeout),
                            ('startup_timeout', self.startup_timeout)):
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not value > 0 or not math.isfinite(value)):
                raise ConfigurationError(f'{name} {value!r} s; expected a finite time > 0')
        factor = self.realtime_factor
        if (isinstance(factor, bool) or not isinstance(factor, (int, float))
                or not factor > 0 or not math.isfinite(factor)):
            raise ConfigurationError(f'realtime_factor {factor!r}; expected a finite number '
                                     '> 0 of simulated seconds per wall second')


class DynamicsGate:
    """The rule of the dynamics: when a step may be integrated, what is published, when to
    report, hold or stop. Every method takes the wall time ``now`` [s] and returns items
    (``apcs_common.core``: ``(topic, bytes)`` to publish, ``Diagnostic`` statuses); a
    transport publishes them in order and stops once ``exit_code`` is set.

    Args:
        plant: the plant it drives (:class:`SteppedPlant`).
        config: the lock-step parameters.
        node_name: for diagnostics.
        observers_ready: a function of the observer names (``wait_for_nodes``) that says
            whether they all subscribe to every truth topic (the transport's graph query);
            None: no observers can be seen, they count as ready.
        admit: a function ``(run_nodes, now) -> (clear, refusal)``, the transport's look at
            its domain before t = 0 is left (``apcs_common.ros.foreign``): not clear, wait;
            a refusal, stop with ``EXIT_REFUSED``. None, or no ``run_nodes``: not checked.
            If it has an attribute ``absent`` (the run's nodes its last look did not find),
            a wait that still has some once ``startup_timeout`` has passed stops the run
            (``EXIT_STOPPED``), naming them.
    """

    def __init__(self, plant: SteppedPlant, config: DynamicsConfig,
                 observers_ready: Callable[[Sequence[str]], bool] | None = None,
                 admit: Callable[[Sequence[str], float], tuple[bool, str]] | None = None):
        self.plant = plant
        self.config = config
        self.observers_ready = observers_ready
        self.admit = admit if config.run_nodes else None
        self.schedule = InputSchedule([RequiredInput(topic, period)
                                       for topic, period in config.inputs])
        self.end = config.end_ns
        self.exit_code: int | None = None
        self.status = ''                            # the final status line
        self._observers = list(config.observers)
        self._progress = {topic: -1 for topic in config.progress_topics}
        self._progress_waiting_since: float | None = None
        self._dropped: dict[str, int] = {}      # progress topic -> time it was dropped [ns]
        self._lost_at: dict[str, int] = {}      # input -> time it was marked lost [ns]
        self.held_count = 0         # times the run waited for a progress topic, inputs all in
        self.held_s = 0.0           # and the wall time it waited [s]
        self._wall0: float | None = None           # start()
        self._wall_start: float | None = None      # when t = 0 was left
        self._output_periods = tuple(config.output_periods.items())
        self._distinct_periods = tuple(sorted(set(config.output_periods.values())))
        self._namespace = config.namespace.rstrip('/')

    # -- entry points ----------------------------------------------------------------------
    def start(self, now: float) -> list:
        """The outputs of t = 0; in lock-step, integration as far as the inputs allow."""
        self._wall0 = now
        out: list = []
        self._publish(out)
        if self.config.mode == 'lockstep':
            self._advance(now, out)
        return out

    def command(self, topic: str, stamp: int, message: Any, now: float) -> list:
        """A command message stamped ``stamp`` (section 4; real-time: applied at once)."""
        out: list = []
        if self.config.mode == 'realtime' or topic not in self.schedule.inputs:
            self._apply(topic, message, stamp, out)
            return out
        problem = self.schedule.offer(topic, stamp, message, self.plant.t_ns)
        if problem:
            self._diagnose(out, 'ERROR', topic, f'rejected {self._name(topic)}: {problem}')
        self._advance(now, out)
        return out

    def progress(self, topic: str, stamp: int, now: float) -> list:
        """An observer reports the time it has processed (section 6)."""
        out: list = []
        if topic in self._progress:
            self._progress[topic] = max(self._progress[topic], stamp)
        self._advance(now, out)
        return out

    def reject(self, topic: str, text: str) -> list:
        """A message on ``topic`` that could not be read (a transport's decoding error)."""
        out: list = []
        self._diagnose(out, 'ERROR', topic, f'rejected a message on {self._name(topic)}: {text}')
        return out

    def poll(self, now: float) -> list:
        """The watchdog (lock-step: timeouts, section 5) or the pacing (real time, section 7)."""
        out: list = []
        if self.exit_code is not None:
            return out
        if self.config.mode == 'realtime':
            self._pace(now, out)
        else:
            self._watchdog(now, out)
        return out

    def deadline(self) -> float | None:
        """The wall time at which ``poll`` next has something to do, if it is known (a wait
        that ``poll`` has not seen yet starts at the next ``poll``: None)."""
        if self.exit_code is not None or self._wall0 is None:
            return None
        config = self.config
        t = self.plant.t_ns
        if config.mode == 'realtime':
            if t == 0 and self._observers:       # waiting for them: no time is due yet
                return None
            if t >= self.end:                    # waiting for the observers' progress
                since = self._progress_waiting_since
                return None if since is None else since + config.input_timeout
            return self._wall0 + (t + self.plant.step_ns) * 1e-9 / config.realtime_factor
        timeout = config.startup_timeout if t == 0 else config.input_timeout
        times = [since + timeout for since in self.schedule.waiting_since(t)]
        if t == 0 and (self._observers or self.admit is not None):
            times.append(self._wall0 + timeout)
        if self._progress_waiting_since is not None:
            times.append(self._progress_waiting_since + timeout)
        return min(times) if times else None

    @property
    def waiting_for(self) -> list[str]:
        """What the run waits for now (input topics, observers, nodes of the run not seen
        yet, progress topics)."""
        t = self.plant.t_ns
        names = [inp.topic for inp in self.schedule.missing(t)]
        if t == 0 and self._observers:
            names += self._observers
        if t == 0:
            names += self._absent_nodes()
        return names + [topic for topic, done in self._progress.items()
                        if t - done > self.config.progress_window_ns]

    # -- the rule --------------------------------------------------------------------------
    def _apply(self, topic: str, message: Any, stamp: int, out: list) -> None:
        """Validate and apply one command; a bad one is reported and not integrated."""
        try:
            self.plant.apply(topic, message)
        except ValueError as exc:
            self._diagnose(out, 'ERROR', topic, f'rejected {self._name(topic)} stamped '
                           f'{format_time(stamp)}: {exc}; keeping the last valid value')

    def _advance(self, now: float, out: list) -> None:
        plant = self.plant
        schedule = self.schedule
        while self.exit_code is None:
            t = plant.t_ns
            if t >= self.end:
                if not self._behind(t, 0, now):     # observers have caught up: nothing cut off
                    self._finish(now, out)
                return
            if (schedule.missing(t) or (t == 0 and not self._observers_ready())
                    or (t == 0 and not self._admitted(now, out))
                    or self._behind(t, self.config.progress_window_ns, now)):
                return                      # wait: a message or the watchdog calls again
            if self._progress_waiting_since is not None:    # an observer held the run
                self.held_count += 1
                self.held_s += now - self._progress_waiting_since
                self._progress_waiting_since = None
            for topic, message in schedule.take(t).items():
                self._apply(topic, message, t, out)
            if self._wall_start is None:
                self._wall_start = now
            self._integrate_to(min(schedule.next_due(t), self._next_output(t), self.end), out)

    def _integrate_to(self, target: int, out: list) -> None:
        plant = self.plant
        while plant.t_ns < target and self.exit_code is None:
            stop = min(target, self._next_output(plant.t_ns))
            try:
                plant.advance((stop - plant.t_ns) // plant.step_ns)
            except ApcsError as exc:
                self._diagnose(out, 'ERROR', 'plant', str(exc))
                self.exit_code = EXIT_STOPPED
                self.status = f'stopped: {exc}'
                return
            self._publish(out)

    def _publish(self, out: list) -> None:
        t = self.plant.t_ns
        due = [name for name, period in self._output_periods if not t % period]
        if due:
            out.extend(self.plant.outputs(due))

    def _next_output(self, t: int) -> int:
        periods = self._distinct_periods
        if len(periods) == 1:
            period = periods[0]
            return (t // period + 1) * period
        return min((t // period + 1) * period for period in periods)

    def _behind(self, t: int, window: int, now: float) -> bool:
        """True while an observer lags more than ``window`` [ns] behind t."""
        if self._progress and t - min(self._progress.values()) > window:
            if self._progress_waiting_since is None:
                self._progress_waiting_since = now
            return True
        return False

    def _missing_observers(self) -> list[str]:
        """The nodes of wait_for_nodes that do not subscribe yet (all of them if that cannot
        be seen)."""
        if self.observers_ready is None:
            return list(self._observers)
        return [name for name in self._observers if not self.observers_ready([name])]

    def _observers_ready(self) -> bool:
        """True once every node of wait_for_nodes subscribes to every truth topic."""
        if not self._observers:
            return True
        if self.observers_ready is not None and not self.observers_ready(self._observers):
            return False
        self._observers = []
        return True

    def _absent_nodes(self) -> list[str]:
        """The run's nodes the domain check's last look did not find (none once admitted)."""
        return list(getattr(self.admit, 'absent', ())) if self.admit is not None else []

    def _admitted(self, now: float, out: list) -> bool:
        """True once the domain holds the run's nodes, all of them and no other; a refusal
        stops the run."""
        if self.admit is None:
            return True
        clear, refusal = self.admit(self.config.run_nodes, now)
        if refusal:
            self._stop(out, 'domain', refusal)
            self.exit_code = EXIT_REFUSED
            return False
        if clear:
            self.admit = None
        return clear

    def _watchdog(self, now: float, out: list) -> None:
        config = self.config
        t = self.plant.t_ns
        timeout = config.startup_timeout if t == 0 else config.input_timeout
        if (t == 0 and self._observers and now - self._wall0 > timeout
                and not self._observers_ready()):
            self._stop(out, 'observers', f'nodes {self._missing_observers()} did not subscribe '
                       f'to the truth topics within {timeout:g} s (wall); stopping')
            return
        absent = self._absent_nodes() if t == 0 else []
        if absent and now - self._wall0 > timeout:
            self._stop(out, 'nodes', f'nodes {absent} of the run did not appear in the ROS '
                       f'graph within {timeout:g} s (wall); stopping')
            return
        waited = self._progress_waiting_since
        if waited is not None and now - waited > timeout:
            window = 0 if t >= self.end else config.progress_window_ns
            lagging = [topic for topic, done in self._progress.items() if t - done > window]
            text = (f'{lagging} fell more than {config.progress_window_ns * 1e-9:g} s behind '
                    f'{format_time(t)} for {timeout:g} s (wall); {config.on_timeout}')
            if config.on_timeout == 'stop':
                self._stop(out, 'progress', text)
                return
            self._diagnose(out, 'ERROR', 'progress', text)
            for topic in lagging:
                del self._progress[topic]
                self._dropped[topic] = t
            self._progress_waiting_since = None
        for inp in self.schedule.overdue(t, now, timeout):
            text = (f'no message on {self._name(inp.topic)} stamped {format_time(t)} within '
                    f'{timeout:g} s (wall); {config.on_timeout}')
            if config.on_timeout == 'stop':
                self._stop(out, inp.topic, text)
                return
            self._diagnose(out, 'ERROR', inp.topic, text)
            inp.lost = True
            self._lost_at[inp.topic] = t
            self._diagnose(out, 'WARN', inp.topic, f'{self._name(inp.topic)} lost: holding its '
                           'last valid value until it publishes again')
        self._advance(now, out)

    def _pace(self, now: float, out: list) -> None:
        plant = self.plant
        if plant.t_ns == 0 and self._observers:
            # as in lock-step, t = 0 is left only once the nodes of wait_for_nodes subscribe
            # (a recorder or live viewer that matched late would miss the first messages);
            # simulated time is paced from then
            if self._observers_ready():
                self._wall0 = now
            else:
                timeout = self.config.startup_timeout
                if now - self._wall0 > timeout:
                    self._stop(out, 'observers', f'nodes {self._missing_observers()} did not '
                               f'subscribe to the truth topics within {timeout:g} s (wall); '
                               'stopping')
                return
        if self._wall_start is None:
            self._wall_start = self._wall0
        # simulated time due by now, at most the last a stamp holds (a factor of 1e300)
        target = seconds_to_ns(min(self.config.realtime_factor * max(now - self._wall0, 0.0),
                                   MAX_TIME_S))
        target = min(target - target % plant.step_ns, self.end)
        if target > plant.t_ns:
            self._integrate_to(target, out)
        if plant.t_ns >= self.end and self.exit_code is None:
            if self._behind(plant.t_ns, 0, now):
                # as in lock-step, the end waits for the observers of progress_topics (the
                # recorder, the live viewer) to catch up: progress() finishes the run once they
                # have; after input_timeout the run ends without them, saying so (incomplete)
                if now - self._progress_waiting_since <= self.config.input_timeout:
                    return
                for topic, done in list(self._progress.items()):
                    if done < plant.t_ns:
                        del self._progress[topic]
                        self._dropped[topic] = plant.t_ns
            self._finish(now, out)

    def _stop(self, out: list, name: str, text: str) -> None:
        self._diagnose(out, 'ERROR', name, text)
        self.exit_code = EXIT_STOPPED
        self.status = f'stopped: {text}'

    def _finish(self, now: float, out: list) -> None:
        simulated = self.plant.t_ns * 1e-9
        wall = now - (self._wall_start if self._wall_start is not None else now)
        speed = f', {simulated / wall:.1f} x real time' if wall > 0 else ''
        held = (f'; held {self.held_count} times ({self.held_s:.3f} s) by '
                f'{sorted(self._progress)}' if self._progress else '')
        faults = self._faults()
        if faults:
            self.status = (f'end_time {format_time(self.plant.t_ns)} reached, but the run is '
                           f'incomplete: {"; ".join(faults)} (final state sha256 '
                           f'{self.plant.digest()}; status {EXIT_INCOMPLETE})')
            self._diagnose(out, 'ERROR', 'finished', self.status)
            self.exit_code = EXIT_INCOMPLETE
            return
        self.status = (f'end_time {format_time(self.plant.t_ns)} reached: {simulated:g} s '
                       f'simulated in {wall:.3f} s wall{speed}; final state sha256 '
                       f'{self.plant.digest()}{held}')
        self._diagnose(out, 'OK', 'finished', self.status)
        self.exit_code = 0

    def _faults(self) -> list[str]:
        """What makes a run that reached end_time incomplete: inputs still lost (held since),
        progress topics no longer waited for (what they recorded may miss messages)."""
        faults = [f'{self._name(inp.topic)} lost at {format_time(self._lost_at[inp.topic])} '
                  'and never came back (its last valid value held)'
                  for inp in self.schedule.inputs.values() if inp.lost]
        faults += [f'{self._name(topic)} fell behind and was dropped at {format_time(t)} '
                   '(the recording may miss messages after it)'
                   for topic, t in self._dropped.items()]
        return faults

    def _diagnose(self, out: list, level: str, name: str, message: str) -> None:
        out.append(Diagnostic(self.plant.t_ns, level, name, message))

    def _name(self, topic: str) -> str:
        return topic if topic.startswith('/') else f'{self._namespace}/{topic}'
