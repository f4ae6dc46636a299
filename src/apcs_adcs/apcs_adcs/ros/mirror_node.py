"""The ``mirror_pd`` node: the rclpy adapter of :class:`apcs_adcs.core.MirrorPdCore`
(namespace ``/apcs`` unless given or remapped). I/O and parameters: src/apcs_adcs/MIRROR_PD.md."""

from __future__ import annotations

import sys

from apcs_common.ros.core_node import CoreNode, main_of

from ..core import MirrorPdCore


class MirrorPdNode(CoreNode):
    CORE = MirrorPdCore
    NAMESPACE = '/apcs'


main = main_of(MirrorPdNode)


if __name__ == '__main__':
    sys.exit(main())
