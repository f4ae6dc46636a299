"""The ``sensors`` node: the rclpy adapter of :class:`apcs_sensors.core.SensorsCore`
(namespace ``/apcs`` unless given or remapped, ``-r __ns:=...``)."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import SensorsCore


class SensorsNode(CoreNode):
    CORE = SensorsCore
    NAMESPACE = '/apcs'
    SUMMARY = ('The sensors: each hosted sensor answers every tick of its period with one '
               'measurement (sensors/*) of its truth topic (truth/*): noise, bias, scale '
               'factor, quantisation, range, latency and faults.')
    NOTES = ("The parameters <sensor>.* are declared for each sensor that 'sensors' names: "
             "those listed are for the value given ('sensors' defaults to earth, gyro, rf and "
             "apm; --help --ros-args -p sensors:=[mirror] lists the mirror sensor's).")


main = main_of(SensorsNode)


if __name__ == '__main__':
    sys.exit(main())
