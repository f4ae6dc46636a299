"""ROS 2 launch file for users with a full ROS 2 Jazzy install (ros2 launch, launch_ros).

    ros2 launch apcs_bringup apcs_system.launch.py system:=ets6
    ros2 launch apcs_bringup apcs_system.launch.py system:=/path/to/my_system.yaml

It reads the same system description as apcs-launch (a file, or the name of one installed with
apcs_bringup) and starts one Node action per node, with its package and executable, in
the description's namespace, with use_sim_time true and the same parameters (the dynamics'
input periods derived from their publishers, as apcs-launch does), once the run has passed
apcs-launch's check (``apcs-launch SYSTEM --check``; a fault is an error before any node
starts). Set the DDS
environment yourself first (source scripts/env.sh: the loopback-only profile, a domain id).

The PyPI wheels do not include launch or launch_ros, so ros2 launch itself does not run here:
tests/test_launch_file.py runs this file against stand-ins of the launch API and checks every
Node it makes against the system description and the packages' executables. apcs-launch is the
tested way to start a system; it also forwards logs, checks for
Fast DDS profile errors and stops every node when the run ends.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from apcs_bringup.check import check
from apcs_bringup.system import load_system
from apcs_common.resources import system_file


def _nodes(context):
    system = load_system(system_file(LaunchConfiguration('system').perform(context)))
    # apcs-launch's check of the run (apcs-launch SYSTEM --check), and its plan: the dynamics'
    # input periods derived from their publishers
    derived = check(system).extra
    actions = []
    for spec in system.nodes:
        parameters = [str(path) for path in spec.params_files]
        parameters.append({'use_sim_time': True, **spec.parameters,
                           **derived.get(spec.name, {})})
        # package and executable as `ros2 run` takes them (lib/<package>/<executable> of the
        # install space); a node given by a path has no package and runs from that path
        actions.append(Node(package=spec.package or None, executable=spec.executable,
                            name=spec.name, namespace=system.namespace, parameters=parameters,
                            arguments=list(spec.args), output='screen'))
    return actions


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('system', description='apcs system description (YAML)'),
        OpaqueFunction(function=_nodes),
    ])
