"""The ``acs`` node: the rclpy adapter of :class:`apcs_acs.core.AcsCore` (namespace ``/apcs``
unless given or remapped). See src/apcs_acs/README.md for the I/O and parameter tables."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import AcsCore


class AcsNode(CoreNode):
    CORE = AcsCore
    NAMESPACE = '/apcs'
    SUMMARY = ('The attitude controller (ACS): one body control torque (acs/torque) per tick '
               'of its period from sensors/attitude and sensors/gyro (three-axis PID with '
               'roll-off, notch, torque limits and anti-windup).')


main = main_of(AcsNode)


if __name__ == '__main__':
    sys.exit(main())
