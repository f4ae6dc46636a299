"""Damaged bags for every bag tool (apcs-pointing, apcs-analyze, apcs-replay, apcs-bag-salvage).

A valid bag is written once per corpus run (``base``: four topics of an apcs run, 30 s at
50 Hz, three MCAP chunks; the same as sqlite3), straight with BagWriter and no system run;
each case copies it and damages it in one way: only the MCAP magic, cut at several points, a
bit flipped in a chunk's records, a chunk's header, the message index, the summary or the
footer, metadata.yaml missing, lying (type, topic, count, QoS, times) or not YAML, an empty
folder, the .mcap replaced by a directory, a sqlite3 bag damaged. Every case expects one line
naming the fault; apcs-replay refuses the bag before ROS starts.
"""

from __future__ import annotations

import atexit
import shutil
import struct
import tempfile
from pathlib import Path

from bagdata import write_run_bag
from badinput import case

from launching import domain_id

MAGIC = b'\x89MCAP0\r\n'
REPLAY_ENV = {'ROS_DOMAIN_ID': str(domain_id())}
_BASE: dict[str, Path] = {}


def base(storage: str = 'mcap') -> Path:
    """The valid bag of this corpus run (written on first use, removed at exit)."""
    if storage not in _BASE:
        root = Path(tempfile.mkdtemp(prefix='apcs-corpus-bag-'))
        atexit.register(shutil.rmtree, root, True)
        _BASE[storage] = write_run_bag(root / 'run', storage)
    return _BASE[storage]


def copy(folder: Path, storage: str = 'mcap') -> Path:
    bag = folder / 'run'
    shutil.copytree(base(storage), bag)
    return bag


def mcap_of(bag: Path) -> Path:
    return bag / 'run.mcap'


def records(data: bytes):
    """(opcode, offset, length) of the top-level records of an MCAP file."""
    offset = 8
    while offset + 9 <= len(data):
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        yield opcode, offset, length
        offset += 9 + length


def nth(data: bytes, opcode: int, n: int = 1) -> tuple[int, int]:
    """offset and length of the n-th (1-based) top-level record of ``opcode``."""
    found = [(offset, length) for op, offset, length in records(data) if op == opcode]
    return found[n - 1]


def flip(data: bytes, at: int, bit: int = 0) -> bytes:
    out = bytearray(data)
    out[at] ^= 1 << bit
    return bytes(out)


def damage_mcap(change):
    """A build: the bag copied, its MCAP file's bytes replaced by ``change(bytes)``."""
    def build(folder: Path) -> list[str]:
        bag = copy(folder)
        path = mcap_of(bag)
        path.write_bytes(change(path.read_bytes()))
        return [str(bag)]
    return build


def damage_metadata(change):
    """A build: the bag copied, its metadata.yaml's text replaced by ``change(text)``."""
    def build(folder: Path) -> list[str]:
        bag = copy(folder)
        path = bag / 'metadata.yaml'
        path.write_text(change(path.read_text()))
        return [str(bag)]
    return build


def damage_sqlite(change):
    def build(folder: Path) -> list[str]:
        bag = copy(folder, 'sqlite3')
        path = bag / 'run.db3'
        path.write_bytes(change(path.read_bytes()))
        return [str(bag)]
    return build


def built(fn):
    """A build from a function ``fn(folder) -> bag path``."""
    return lambda folder: [str(fn(folder))]


def _no_metadata(folder: Path) -> Path:
    bag = copy(folder)
    (bag / 'metadata.yaml').unlink()
    return bag


def _no_metadata_cut(folder: Path) -> Path:
    bag = _no_metadata(folder)
    data = mcap_of(bag).read_bytes()
    mcap_of(bag).write_bytes(data[:len(data) // 2])
    return bag


def _metadata_directory(folder: Path) -> Path:
    bag = copy(folder)
    (bag / 'metadata.yaml').unlink()
    (bag / 'metadata.yaml').mkdir()
    return bag


def _mcap_directory(folder: Path) -> Path:
    bag = copy(folder)
    mcap_of(bag).unlink()
    mcap_of(bag).mkdir()
    return bag


def _mcap_missing(folder: Path) -> Path:
    bag = copy(folder)
    mcap_of(bag).unlink()
    return bag


def _unlisted_file(folder: Path) -> Path:
    bag = copy(folder)
    (bag / 'other.mcap').write_bytes(mcap_of(bag).read_bytes())
    return bag


def _empty_folder(folder: Path) -> Path:
    (folder / 'run').mkdir()
    return folder / 'run'


def _bare_flipped(folder: Path) -> Path:
    data = mcap_of(base()).read_bytes()
    offset, length = nth(data, 0x06, 2)
    path = folder / 'alone.mcap'
    path.write_bytes(flip(data, offset + 9 + length // 2))
    return path


def _not_a_bag_file(folder: Path) -> Path:
    path = folder / 'run.txt'
    path.write_text('not a bag\n')
    return path


def _chunk_body(n: int):
    def change(data: bytes) -> bytes:
        offset, length = nth(data, 0x06, n)
        return flip(data, offset + 9 + length // 2, 3)
    return change


def _chunk_field(n: int, field_offset: int, bit: int = 0):
    """a bit of chunk ``n``'s header: 0 start time, 16 uncompressed size, 24 CRC, 28 the
    compression's length"""
    def change(data: bytes) -> bytes:
        offset, _ = nth(data, 0x06, n)
        return flip(data, offset + 9 + field_offset, bit)
    return change


def _chunk_length(data: bytes) -> bytes:
    offset, _ = nth(data, 0x06, 2)
    return flip(data, offset + 1 + 6, 2)          # the record length's 7th byte: huge


def _message_index(data: bytes) -> bytes:
    offset, length = nth(data, 0x07, 5)           # chunk 2's first (four per chunk)
    return flip(data, offset + 9 + length - 3)     # an entry's offset


def _summary(opcode: int):
    def change(data: bytes) -> bytes:
        found = [(o, n) for op, o, n in records(data) if op == opcode]
        offset, length = found[-1]
        return flip(data, offset + 9 + length // 2)
    return change


def _footer(field_offset: int):
    """a bit of the footer: 9 summary start, 17 summary offset start, 25 summary CRC,
    29 the closing magic"""
    def change(data: bytes) -> bytes:
        return flip(data, len(data) - 37 + field_offset, 1)
    return change


def _cut(fraction: float):
    return lambda data: data[:int(len(data) * fraction)]


def _after_chunk(n: int):
    def change(data: bytes) -> bytes:
        offset, _ = nth(data, 0x06, n + 1)
        return data[:offset]                       # chunk n and its message index complete
    return change


def _replace(old: str, new: str, count: int = 1, last: bool = False):
    def change(text: str) -> str:
        assert old in text, old
        if last:                                   # the last occurrence only
            head, _, tail = text.rpartition(old)
            return head + new + tail
        return text.replace(old, new, count)
    return change


def _count_of(topic: str, delta: int):
    def change(text: str) -> str:
        lines = text.splitlines(keepends=True)
        at = next(i for i, line in enumerate(lines) if line.strip() == f'name: {topic}')
        start = max(i for i in range(at) if 'message_count:' in lines[i])
        key, value = lines[start].split(':')
        lines[start] = f'{key}: {int(value) + delta}\n'
        return ''.join(lines)
    return change


def _drop_topic(topic: str):
    def change(text: str) -> str:
        import yaml
        data = yaml.safe_load(text)
        info = data['rosbag2_bagfile_information']
        info['topics_with_message_count'] = [
            t for t in info['topics_with_message_count'] if t['topic_metadata']['name'] != topic]
        return yaml.safe_dump(data)
    return change


# -- the damages, each a build of the bag and what its error names --------------------------
MCAP_DAMAGES = {
    'only-the-mcap-magic': (damage_mcap(lambda data: MAGIC), ('only the MCAP magic',)),
    'mcap-empty': (damage_mcap(lambda data: b''), ('empty',)),
    'cut-in-the-header': (damage_mcap(lambda data: data[:20]), ('header',)),
    'cut-in-chunk-1': (damage_mcap(_cut(0.2)), ('cut short', 'apcs-bag-salvage cannot')),
    'cut-at-half': (damage_mcap(_cut(0.5)), ('cut short', 'apcs-bag-salvage')),
    'cut-at-90-percent': (damage_mcap(_cut(0.9)), ('cut short', 'apcs-bag-salvage')),
    'cut-after-chunk-2': (damage_mcap(_after_chunk(2)), ('without its data end',
                                                         'recovers the 2 complete chunks')),
    'cut-in-the-footer': (damage_mcap(lambda data: data[:-20]), ('footer', 'apcs-bag-salvage')),
    'bit-flip-in-chunk-2-records': (damage_mcap(_chunk_body(2)),
                                    ('chunk 2 (t ', 'CRC mismatch', 'apcs-bag-salvage')),
    'bit-flip-in-chunk-1-records': (damage_mcap(_chunk_body(1)),
                                    ('chunk 1 (t 0.000-', 'CRC mismatch')),
    'bit-flip-in-chunk-crc': (damage_mcap(_chunk_field(3, 24)), ('chunk 3 (t ', 'CRC mismatch')),
    'bit-flip-in-chunk-start-time': (damage_mcap(_chunk_field(2, 1, 5)),
                                     ('chunk 2 (t ', 'its header says t 11020008192-',
                                      'its messages are at 11020000000-')),
    'bit-flip-in-chunk-size': (damage_mcap(_chunk_field(2, 16, 4)),
                               ('chunk 2 (t ', 'bytes of records')),
    'bit-flip-in-chunk-compression': (damage_mcap(_chunk_field(2, 28, 2)),
                                      ('chunk 2 (t ', 'damaged')),
    'bit-flip-in-chunk-record-length': (damage_mcap(_chunk_length),
                                        ('chunk record at byte', 'its length damaged')),
    'bit-flip-in-message-index': (damage_mcap(_message_index),
                                  ('chunk 2 (t ', 'message index', 'entry')),
    'bit-flip-in-chunk-index': (damage_mcap(_summary(0x08)), ('summary', 'CRC')),
    'bit-flip-in-statistics': (damage_mcap(_summary(0x0B)), ('summary', 'CRC')),
    'bit-flip-in-footer-summary-start': (damage_mcap(_footer(9)), ('summary starts',)),
    'bit-flip-in-footer-crc': (damage_mcap(_footer(25)), ('summary', 'CRC')),
    'bit-flip-in-closing-magic': (damage_mcap(_footer(30)), ('closing magic',)),
    'mcap-is-a-directory': (built(_mcap_directory), ('is a directory',)),
    'mcap-missing': (built(_mcap_missing), ('run.mcap', 'no such file')),
    'unlisted-file': (built(_unlisted_file), ('other.mcap', 'not among the files')),
}
METADATA_DAMAGES = {
    'metadata-missing': (built(_no_metadata), ('no metadata.yaml', 'intact')),
    'metadata-missing-and-mcap-cut': (built(_no_metadata_cut), ('no metadata.yaml', 'damaged')),
    'metadata-not-yaml': (damage_metadata(lambda text: text + '  bad: [unclosed\n'),
                          ('metadata.yaml', 'not valid YAML', 'apcs-bag-salvage',
                           'run.mcap (intact)')),
    'metadata-empty': (damage_metadata(lambda text: ''), ('metadata.yaml', 'empty')),
    'metadata-a-list': (damage_metadata(lambda text: '- 1\n- 2\n'),
                        ('metadata.yaml', 'mapping')),
    'metadata-is-a-directory': (built(_metadata_directory), ('metadata.yaml', 'directory')),
    'metadata-cut-short': (damage_metadata(lambda text: text[:len(text) // 2]),
                           ('metadata.yaml',)),
    'metadata-type-lies': (damage_metadata(_replace('type: geometry_msgs/msg/Vector3Stamped',
                                                    'type: geometry_msgs/msg/Vector3')),
                           ('/apcs/truth/beam', "'geometry_msgs/msg/Vector3'",
                            'geometry_msgs/msg/Vector3Stamped')),
    'metadata-topic-lies': (damage_metadata(_replace('name: /apcs/truth/beam',
                                                     'name: /apcs/truth/beem')),
                            ('/apcs/truth/beem',)),
    'metadata-count-lies': (damage_metadata(_count_of('/apcs/truth/beam', -1)),
                            ('/apcs/truth/beam', '1500', '1501')),
    'metadata-file-count-lies': (damage_metadata(_replace('message_count: 6004',
                                                          'message_count: 6003')),
                                 ('files: run.mcap: message_count 6003', '6004')),
    'metadata-total-count-lies': (damage_metadata(_replace('message_count: 6004',
                                                           'message_count: 6005', last=True)),
                                  ('message_count 6005, the files hold 6004',)),
    'metadata-topic-missing': (damage_metadata(_drop_topic('/apcs/truth/modes')),
                               ('/apcs/truth/modes', 'does not list')),
    'metadata-qos-lies': (damage_metadata(_replace('reliability: reliable',
                                                   'reliability: best_effort')),
                          ('/apcs/truth/beam', 'offered QoS', "reliability 'best_effort'",
                           "'reliable'")),
    'metadata-serialization-lies': (damage_metadata(_replace('serialization_format: cdr',
                                                             'serialization_format: cdrx')),
                                    ('serialization format', 'cdrx')),
    'metadata-start-lies': (damage_metadata(_replace('nanoseconds_since_epoch: 0',
                                                     'nanoseconds_since_epoch: 5')),
                            ('files: run.mcap', 'starting_time 5')),
    'metadata-duration-lies': (damage_metadata(_replace('nanoseconds: 30000000000',
                                                        'nanoseconds: 29000000000')),
                               ('duration 29000000000',)),
    'metadata-version-10': (damage_metadata(_replace('version: 9', 'version: 10')),
                            ('version', '10')),
    'metadata-storage-lies': (damage_metadata(_replace('storage_identifier: mcap',
                                                       'storage_identifier: sqlite3')),
                              ('run.mcap', 'sqlite3')),
    'metadata-storage-unknown': (damage_metadata(_replace('storage_identifier: mcap',
                                                          'storage_identifier: bag')),
                                 ('storage_identifier', "'bag'")),
    'metadata-file-listed-twice': (damage_metadata(_replace('- run.mcap',
                                                            '- run.mcap\n  - run.mcap')),
                                   ('relative_file_paths', "['run.mcap'] listed twice")),
    'metadata-file-missing': (damage_metadata(_replace('- run.mcap', '- other.mcap')),
                              ('other.mcap', 'no such file')),
    'metadata-count-not-a-number': (damage_metadata(_replace('message_count: 6004',
                                                             'message_count: many')),
                                    ('files[0].message_count', 'many')),
    'metadata-top-count-not-a-number': (damage_metadata(_replace('message_count: 6004',
                                                                 'message_count: many',
                                                                 last=True)),
                                        ('rosbag2_bagfile_information.message_count', 'many')),
    'metadata-compressed': (damage_metadata(_replace("compression_mode: ''",
                                                     'compression_mode: FILE')),
                            ('compression_mode', 'FILE')),
    'metadata-alias-bomb': (damage_metadata(lambda text: text + ''.join(
        f'x{k}: &a{k} [{", ".join([f"*a{k - 1}"] * 9)}]\n' if k else 'x0: &a0 [1]\n'
        for k in range(12))), ('metadata.yaml',)),
}
OTHER_DAMAGES = {
    'empty-folder': (built(_empty_folder), ('no metadata.yaml', 'no .mcap or .db3')),
    'no-such-bag': (lambda folder: [str(folder / 'nothing')],
                    ('nothing', 'no such file or folder')),
    'a-text-file': (built(_not_a_bag_file), ('run.txt', 'not a bag')),
    'bare-mcap-bit-flip': (built(_bare_flipped), ('alone.mcap', 'chunk 2 (t ', 'CRC mismatch')),
}


def _sqlite_page(data: bytes) -> bytes:
    page = struct.unpack_from('>H', data, 16)[0] or 65536
    out = bytearray(data)
    out[page:page + 64] = b'\xa5' * 64                # the second page's header: garbage
    return bytes(out)


SQLITE_DAMAGES = {
    'sqlite-cut-at-half': (damage_sqlite(_cut(0.5)), ('run.db3', 'SQLite')),
    'sqlite-header-damaged': (damage_sqlite(lambda data: b'XQLite' + data[6:]),
                              ('run.db3', 'not an SQLite database')),
    'sqlite-page-damaged': (damage_sqlite(_sqlite_page), ('run.db3', 'SQLite')),
    'sqlite-empty': (damage_sqlite(lambda data: b''), ('run.db3', 'empty')),
    'sqlite-metadata-count-lies': (
        lambda folder: _sqlite_metadata(folder, _count_of('/apcs/truth/beam', 2)),
        ('/apcs/truth/beam', '1503', '1501')),
    'sqlite-metadata-type-lies': (
        lambda folder: _sqlite_metadata(folder, _replace(
            'type: std_msgs/msg/Float64MultiArray', 'type: std_msgs/msg/Float32MultiArray')),
        ('/apcs/truth/modes', 'Float32MultiArray')),
}


def _sqlite_metadata(folder: Path, change) -> list[str]:
    bag = copy(folder, 'sqlite3')
    path = bag / 'metadata.yaml'
    path.write_text(change(path.read_text()))
    return [str(bag)]


def _unknown_type(folder: Path) -> list[str]:
    """truth/modes of a type no one has: renamed in the file (its CRCs written anew) and in
    metadata.yaml alike, so the bag is intact and consistent."""
    from apcs_bags.integrity import CHUNK, DATA_END, seal_mcap
    bag = copy(folder)
    old, new = b'std_msgs/msg/Float64MultiArray', b'std_msgs/msg/Float64MultiArrax'
    data = bytearray(mcap_of(bag).read_bytes().replace(old, new))
    for opcode, offset, _ in records(bytes(data)):
        if opcode == CHUNK:
            data[offset + 9 + 24:offset + 9 + 28] = bytes(4)        # no CRC: sealed below
        if opcode == DATA_END:
            data[offset + 9:offset + 13] = bytes(4)
            break
    data[-12:-8] = bytes(4)
    mcap_of(bag).write_bytes(bytes(data))
    seal_mcap(mcap_of(bag))
    meta = bag / 'metadata.yaml'
    meta.write_text(meta.read_text().replace(old.decode(), new.decode()))
    return [str(bag)]


UNKNOWN = ('/apcs/truth/modes', 'std_msgs/msg/Float64MultiArrax')


READERS = {'pointing': ('apcs-pointing', {}), 'analyze': ('apcs-analyze', {}),
           'replay': ('apcs-replay', REPLAY_ENV)}
# every damage for apcs-pointing; for the other two readers those that differ in where they
# are found (the readers share one check: apcs_bags.integrity)
EVERY = {**MCAP_DAMAGES, **METADATA_DAMAGES, **OTHER_DAMAGES, **SQLITE_DAMAGES}
SAMPLE = ['only-the-mcap-magic', 'cut-at-half', 'bit-flip-in-chunk-2-records',
          'bit-flip-in-chunk-index', 'mcap-is-a-directory', 'metadata-missing',
          'metadata-type-lies', 'metadata-topic-lies', 'metadata-count-lies', 'empty-folder',
          'sqlite-page-damaged']

CASES = []
for _reader, (_entry, _env) in READERS.items():
    for _name in (EVERY if _reader == 'pointing' else SAMPLE):
        _build, _names = EVERY[_name]
        CASES.append(case(f'bag/{_reader}-{_name}', _entry, _build, *_names, env=_env))


# apcs-bag-salvage: what it cannot repair, one line each
def _salvage(build):
    def salvage_build(folder: Path) -> list[str]:
        return [*build(folder), str(folder / 'saved')]
    return salvage_build


def _output_exists(folder: Path) -> list[str]:
    bag = copy(folder)
    (folder / 'saved').mkdir()
    return [str(bag), str(folder / 'saved')]


def _output_parent_missing(folder: Path) -> list[str]:
    bag = copy(folder)
    return [str(bag), str(folder / 'no' / 'such' / 'dir' / 'saved')]


def _two_mcaps(folder: Path) -> Path:
    bag = copy(folder)
    shutil.copy(mcap_of(bag), bag / 'second.mcap')
    (bag / 'metadata.yaml').unlink()
    return bag


SALVAGE = {
    'only-the-mcap-magic': (MCAP_DAMAGES['only-the-mcap-magic'][0], ('only the MCAP magic',)),
    'mcap-empty': (MCAP_DAMAGES['mcap-empty'][0], ('empty',)),
    'cut-in-the-header': (MCAP_DAMAGES['cut-in-the-header'][0], ('header',)),
    'cut-in-chunk-1': (MCAP_DAMAGES['cut-in-chunk-1'][0], ('no complete chunk',)),
    'mcap-is-a-directory': (built(_mcap_directory), ('is a directory',)),
    'empty-folder': (built(_empty_folder), ('no .mcap file',)),
    'no-such-bag': (lambda folder: [str(folder / 'nothing')], ('nothing', 'no such')),
    'a-text-file': (built(_not_a_bag_file), ('run.txt', 'not an MCAP file')),
    'sqlite-bag': (lambda folder: [str(copy(folder, 'sqlite3'))], ('MCAP', 'sqlite3')),
    'two-mcap-files': (built(_two_mcaps), ('2 .mcap files',)),
}
for _name, (_build, _names) in SALVAGE.items():
    CASES.append(case(f'bag/salvage-{_name}', 'apcs-bag-salvage', _salvage(_build), *_names))
CASES += [
    case('bag/analyze-unknown-type', 'apcs-analyze', _unknown_type, *UNKNOWN,
         'ROS 2 Jazzy message types'),
    case('bag/replay-unknown-type', 'apcs-replay', _unknown_type, *UNKNOWN, 'cannot be imported',
         env=REPLAY_ENV),
    case('bag/salvage-unknown-type', 'apcs-bag-salvage', _salvage(_unknown_type), *UNKNOWN,
         'unknown type'),
    case('bag/salvage-output-exists', 'apcs-bag-salvage', _output_exists, 'saved', 'exists'),
    case('bag/salvage-output-parent-missing', 'apcs-bag-salvage', _output_parent_missing,
         'no/such/dir', 'does not exist'),
    case('bag/salvage-one-argument', 'apcs-bag-salvage', lambda folder: [str(copy(folder))],
         'output'),
]
