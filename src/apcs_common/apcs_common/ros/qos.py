"""QoS profiles of the lock-step contract (docs/LOCKSTEP.md section 2)."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# 10 s of history at 100 Hz: a late-matching reader (the recorder, whose discovery of a
# controller can lag while seven processes start) still gets every message from t = 0
LOCKSTEP_DEPTH = 1000

LOCKSTEP_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH)

# TRANSIENT_LOCAL so that the statuses published at start-up reach a recorder or monitor that
# joins later; VOLATILE readers match it too
DIAGNOSTICS_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST, depth=100)
