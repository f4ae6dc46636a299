"""QoS profiles of the lock-step contract (docs/LOCKSTEP.md section 2)."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOCKSTEP_DEPTH = 100

LOCKSTEP_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH)

# TRANSIENT_LOCAL so that the statuses published at start-up reach a recorder or monitor that
# joins later; VOLATILE readers match it too
DIAGNOSTICS_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST, depth=100)
