"""The ``adcs`` node: the rclpy adapter of :class:`apcs_adcs.core.AdcsCore` (namespace
``/apcs`` unless given or remapped). I/O and parameters: src/apcs_adcs/README.md."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import AdcsCore


class AdcsNode(CoreNode):
    CORE = AdcsCore
    NAMESPACE = '/apcs'
    SUMMARY = ('The antenna drive controller (ADCS): one APM torque (adcs/torque) per tick of '
               'its period from sensors/rf, sensors/apm and adcs/command.')


main = main_of(AdcsNode)


if __name__ == '__main__':
    sys.exit(main())
