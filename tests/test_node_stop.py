"""Nodes stop without tracebacks (apcs_common.ros.runner): a SIGINT or SIGTERM that arrives
while a callback publishes, or while the nodes are being created, ends the process with
status 0 and nothing but its own lines on the console."""

import os
import subprocess
import sys
import textwrap

import pytest

from launching import domain_id

# A node run by the runner whose callback signals its own process, then goes on publishing:
# the signal arrives inside the callback, between two publishes. With rclpy's handlers the
# KeyboardInterrupt was raised there and the executor logged "[FATAL] Exception in
# 'subscriptions' callback" (here 'timers') with a traceback.
SCRIPT = textwrap.dedent('''
    import os, signal, sys, time
    from rclpy.node import Node
    from std_msgs.msg import String
    from apcs_common.ros.runner import run_nodes

    number = getattr(signal, sys.argv[1])
    where = sys.argv[2]

    class Chatty(Node):
        def __init__(self, name):
            super().__init__(name)
            self.pub = self.create_publisher(String, 'chatter', 10)
            self.create_timer(0.05, self.tick)
            self.ticks = 0

        def tick(self):
            self.ticks += 1
            if where == 'callback' and self.ticks == 2:
                os.kill(os.getpid(), number)
                for k in range(20):
                    self.pub.publish(String(data=str(k)))
                    time.sleep(0.005)
                print('callback completed', flush=True)

    def second():
        if where == 'startup':
            os.kill(os.getpid(), number)
            time.sleep(0.2)
            print('factory completed', flush=True)
        return Chatty('second')

    sys.exit(run_nodes([('first', lambda: Chatty('first')), ('second', second)], []))
''')


def run_script(tmp_path, signal_name, where):
    script = tmp_path / 'node.py'
    script.write_text(SCRIPT)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id()))
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment(env)
    return subprocess.run([sys.executable, str(script), signal_name, where], env=env,
                          capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)


@pytest.mark.parametrize('signal_name', ['SIGINT', 'SIGTERM'])
def test_a_signal_during_a_callback_lets_it_complete_and_the_node_stops_cleanly(tmp_path,
                                                                                signal_name):
    result = run_script(tmp_path, signal_name, 'callback')
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert 'callback completed' in output
    assert 'Traceback' not in output and 'FATAL' not in output and 'Error occurred' not in output


def test_a_ctrl_c_while_the_nodes_are_created_stops_before_spinning_without_a_traceback(
        tmp_path):
    result = run_script(tmp_path, 'SIGINT', 'startup')
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert 'factory completed' in output
    assert 'Traceback' not in output and 'KeyboardInterrupt' not in output


def test_nodes_stopped_while_they_start_by_a_node_that_fails_at_once_print_no_traceback(
        tmp_path):
    # 'crash' exits at once: apcs-launch stops the others (SIGINT) while they still import
    # rclpy; a KeyboardInterrupt there printed a traceback
    from launching import dynamics_node, launch, write_system
    crash = {'name': 'crash', 'executable': sys.executable,
             'args': ['-c', 'raise SystemExit(1)']}
    system = write_system(tmp_path / 'system.yaml', [
        dynamics_node('apparatus1.yaml', input_topics=['acs/torque'], input_periods=[0.1],
                      input_limits=[5.0]), crash], on_node_exit='stop')
    run = launch(system, '--duration', '1', record=tmp_path / 'bag', timeout=90)
    assert 'crash exited with status 1' in run.output and run.returncode == 1, run.output
    assert 'Traceback' not in run.output and 'KeyboardInterrupt' not in run.output, run.output
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()       # the recorder closed it


@pytest.mark.parametrize('number', ['SIGINT', 'SIGTERM'])
def test_the_replay_stopped_while_it_plays_says_how_far_it_got_and_exits_0(number, tmp_path):
    # rclpy's own handlers shut its context down under the executor, which then raised
    # ExternalShutdownException: a traceback
    import signal
    import time

    from launching import BIN
    from test_node_conventions import write_clock_bag
    bag = write_clock_bag(tmp_path / 'bag', 30)
    process = subprocess.Popen(
        [str(BIN / 'apcs-replay'), str(bag), '--no-clock', '--remap', '/clock:=/stop/clock'],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain_id())))
    try:
        deadline = time.monotonic() + 60     # rclpy loads once the stop handlers are in place
        while '_rclpy_pybind11' not in open(f'/proc/{process.pid}/maps').read():
            assert time.monotonic() < deadline and process.poll() is None, process.communicate()
            time.sleep(0.01)
        time.sleep(2.0)                      # playing, as a rule (at 2 messages per second)
        assert process.poll() is None, process.communicate()
        process.send_signal(getattr(signal, number))
        out, err = process.communicate(timeout=30)
    finally:
        process.kill()
        process.wait()
    assert process.returncode == 0, out + err
    assert 'Traceback' not in out + err, err
    last = out.strip().splitlines()[-1]
    assert last.startswith(f'apcs-replay: stopped ({number}): published ') and \
        last.endswith(f' messages from {bag}'), out
    published = int(last.split('published ')[1].split()[0])
    assert published < 61, last             # not all of the 61 /clock messages
