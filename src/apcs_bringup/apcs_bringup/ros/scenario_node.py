"""The scenario node: the rclpy adapter of :class:`apcs_bringup.scenario.ScenarioCore`."""

from __future__ import annotations

from apcs_common.ros.core_node import CoreNode, main_of

from ..scenario import ScenarioCore


class ScenarioNode(CoreNode):
    CORE = ScenarioCore


main = main_of(ScenarioNode)


if __name__ == '__main__':
    raise SystemExit(main())
