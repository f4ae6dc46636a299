"""The scenario node: the rclpy adapter of :class:`apcs_bringup.scenario.ScenarioCore`."""

from __future__ import annotations

from apcs_common.ros.core_node import CoreNode, main_of

from ..scenario import ScenarioCore


class ScenarioNode(CoreNode):
    CORE = ScenarioCore
    SUMMARY = ('The scenario: disturbance/torque and adcs/command (the timed events of '
               "scenario_file) at every tick of the scenario's period, ticking on /clock or "
               'on tick_topic.')


main = main_of(ScenarioNode)


if __name__ == '__main__':
    raise SystemExit(main())
