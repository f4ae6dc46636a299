"""The ``mirror_pd`` node: the rclpy adapter of :class:`apcs_adcs.core.MirrorPdCore`
(namespace ``/apcs`` unless given or remapped). I/O and parameters: src/apcs_adcs/MIRROR_PD.md."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import MirrorPdCore


class MirrorPdNode(CoreNode):
    CORE = MirrorPdCore
    NAMESPACE = '/apcs'
    SUMMARY = ("Apparatus 2's mirror drive PD: one torque (adcs/torque, on the joint 'joint') "
               'per tick of its period from sensors/apm and adcs/command '
               '(src/apcs_adcs/MIRROR_PD.md).')


main = main_of(MirrorPdNode)


if __name__ == '__main__':
    sys.exit(main())
