"""The topics of the contract (docs/INTERFACES.md) and their message types, for recording."""

import math

from apcs_common.core import HEADERLESS_TYPES
from apcs_common.errors import ConfigurationError

from .frames import TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE

CONTRACT_TOPICS = {   # relative to the namespace unless absolute
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
    'truth/attitude': 'geometry_msgs/msg/QuaternionStamped',
    'truth/rate': 'geometry_msgs/msg/Vector3Stamped',
    'truth/apm': 'sensor_msgs/msg/JointState',
    'truth/beam': 'geometry_msgs/msg/Vector3Stamped',
    'truth/modes': 'std_msgs/msg/Float64MultiArray',
    'sensors/attitude': 'geometry_msgs/msg/Vector3Stamped',
    'sensors/gyro': 'sensor_msgs/msg/Imu',
    'sensors/rf': 'geometry_msgs/msg/Vector3Stamped',
    'sensors/apm': 'sensor_msgs/msg/JointState',
    'acs/torque': 'geometry_msgs/msg/Vector3Stamped',
    'adcs/torque': 'sensor_msgs/msg/JointState',
    'adcs/command': 'geometry_msgs/msg/Vector3Stamped',
    'disturbance/torque': 'geometry_msgs/msg/Vector3Stamped',
}
HEADERLESS = HEADERLESS_TYPES      # types whose CDR does not lead with a stamp
# written into every bag by the recorder itself from the truth (apcs_bags.tfstream), published
# by no node: tf2_msgs has no PyPI wheel (docs/BAGS.md, "Frames")
TF_TOPICS = {TF_TOPIC: TF_TYPE, TF_STATIC_TOPIC: TF_TYPE}


def absolute(topic: str, namespace: str) -> str:
    if topic.startswith('/'):
        return topic
    return f'{namespace.rstrip("/")}/{topic}'


def expected_streams(topics: list, periods: list, namespace: str = '/') -> dict[str, int]:
    """The parameters expected_topics and expected_periods (of the recorder and the live viewer)
    checked: absolute topic name -> period [ns]."""
    if len(topics) != len(periods):
        raise ConfigurationError(f'parameters expected_topics {topics} and expected_periods '
                                 f'{periods}: expected one period per topic')
    recorded = {absolute(topic, namespace) for topic in CONTRACT_TOPICS}
    streams = {}
    for topic, period in zip(topics, periods):
        if not isinstance(topic, str) or absolute(topic, namespace) not in recorded:
            raise ConfigurationError(f'parameter expected_topics: {topic!r} is not a recorded '
                                     f'topic; expected some of {list(CONTRACT_TOPICS)}')
        if (isinstance(period, bool) or not isinstance(period, (int, float))
                or not math.isfinite(period) or not period > 0):
            raise ConfigurationError(f'parameter expected_periods: {period!r} for {topic}; '
                                     'expected a period > 0 [s]')
        streams[absolute(topic, namespace)] = round(period * 1e9)
    return streams
