"""Bags written straight with BagWriter, without a system run, for the bag tests and the bag
corpus (tests/corpus/bag.py)."""

from __future__ import annotations

from pathlib import Path


def _vector(types, t_ns: int, x: float, frame: str) -> object:
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
        frame_id=frame)
    return types['geometry_msgs/msg/Vector3Stamped'](
        header=header, vector=types['geometry_msgs/msg/Vector3'](x=x, y=0.0, z=0.0))


def write_run_bag(path: Path, storage: str = 'mcap', chunk_compression: str = '') -> Path:
    """A small recorded-run-like bag: truth/beam, adcs/command, disturbance/torque and
    truth/modes (200 coordinates) at 50 Hz for 30 s: three chunks of MCAP, uncompressed by
    default (the damage cases flip bytes of the records themselves; the recorder's zstd
    chunks have tests of their own, tests/test_bag_integrity.py)."""
    import numpy as np

    from apcs_bags.bag import TYPESTORE, BagWriter
    types = TYPESTORE.types
    writer = BagWriter(path, storage, chunk_compression)
    vector = 'geometry_msgs/msg/Vector3Stamped'
    for topic in ('/apcs/truth/beam', '/apcs/adcs/command', '/apcs/disturbance/torque'):
        writer.add_topic(topic, vector)
    writer.add_topic('/apcs/truth/modes', 'std_msgs/msg/Float64MultiArray')
    layout = types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0)
    for k in range(1501):
        t = k * 20_000_000
        beam = 1e-5 * np.sin(0.3 * k)
        writer.write('/apcs/truth/beam', t, bytes(TYPESTORE.serialize_cdr(
            _vector(types, t, beam, 'beam'), vector)))
        writer.write('/apcs/adcs/command', t, bytes(TYPESTORE.serialize_cdr(
            _vector(types, t, 0.0, 'beam'), vector)))
        writer.write('/apcs/disturbance/torque', t, bytes(TYPESTORE.serialize_cdr(
            _vector(types, t, 0.0, 'body'), vector)))
        modes = types['std_msgs/msg/Float64MultiArray'](
            layout=layout, data=np.full(200, float(k)))
        writer.write('/apcs/truth/modes', t, bytes(TYPESTORE.serialize_cdr(
            modes, 'std_msgs/msg/Float64MultiArray')))
    writer.close()
    return path
