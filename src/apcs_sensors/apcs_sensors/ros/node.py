"""The ``sensors`` node: the rclpy adapter of :class:`apcs_sensors.core.SensorsCore`
(namespace ``/apcs`` unless given or remapped, ``-r __ns:=...``)."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import SensorsCore


class SensorsNode(CoreNode):
    CORE = SensorsCore
    NAMESPACE = '/apcs'


main = main_of(SensorsNode)


if __name__ == '__main__':
    sys.exit(main())
