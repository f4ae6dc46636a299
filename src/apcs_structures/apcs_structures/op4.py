"""A reader of binary NASTRAN OUTPUT4 files (``OUTPUT4 MGG,KGG,,,//-1/21``), such as the
mass matrix a SOL 103 run writes for ``apcs-fe import-nastran --mass``.

The file is a Fortran sequential unformatted file: every record is framed by its length in
bytes, before and after. A matrix is

- a header record: ncol, nrow, form, type (int32 each), then its name in 8 characters
  (NASTRAN cuts longer names to 8);
- one record per column that has nonzero terms: icol, irow, nw (int32), then nw words of
  values from row irow on (1-based; type 1 real single: one word a value, type 2 real double:
  two words a value);
- an end-of-matrix record whose icol is ncol + 1.

The reader steps from record to record by the record lengths, so that it does not depend on
what the end-of-matrix record holds (MYSTRAN 18 writes one double there, which pyNastran's
``read_op4`` does not expect). Byte order is found from the first record's length. Complex
matrices (types 3, 4) and the sparse ("bigmat") column layout (nrow < 0 in the header) are
refused with a message that says so; so is a file that ends inside a record.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from .errors import FEDataError

#: OUTPUT4 precision codes: (numpy dtype, words per value)
_TYPES = {1: ('f4', 1), 2: ('f8', 2)}


def _records(data: bytes, where: str):
    """(offset, payload) of every record, and the byte order ('<' or '>')."""
    if len(data) < 4:
        raise FEDataError(f'{where}: {len(data)} bytes, not an OUTPUT4 file (expected '
                          'Fortran records framed by their lengths)')
    first_le = struct.unpack_from('<i', data, 0)[0]
    first_be = struct.unpack_from('>i', data, 0)[0]
    order = '<' if first_le == 24 else '>' if first_be == 24 else None
    if order is None:
        raise FEDataError(f'{where}: first record is not an OUTPUT4 matrix header (length '
                          f'{first_le} bytes, expected 24: ncol, nrow, form, type, name); '
                          'an ASCII (formatted) OUTPUT4 file? Write it binary '
                          '(OUTPUT4 ...//-1/UNIT)')
    records = []
    offset = 0
    while offset < len(data):
        if offset + 4 > len(data):
            raise FEDataError(f'{where}: truncated at byte {offset} (a record length cut off)')
        length = struct.unpack_from(order + 'i', data, offset)[0]
        end = offset + 4 + length
        if length < 0 or end + 4 > len(data):
            raise FEDataError(f'{where}: truncated or damaged: the record at byte {offset} '
                              f'says {length} bytes, the file has {len(data) - offset - 8} '
                              'left')
        trailer = struct.unpack_from(order + 'i', data, end)[0]
        if trailer != length:
            raise FEDataError(f'{where}: damaged record at byte {offset}: length {length} '
                              f'before it, {trailer} after it')
        records.append((offset, data[offset + 4:end]))
        offset = end + 4
    return records, order


def read_output4(path: Path) -> dict[str, np.ndarray]:
    """Every matrix of a binary OUTPUT4 file, by name (stripped, upper case), as dense
    float64 arrays (nrow, ncol).

    Raises:
        FEDataError: the file is not a binary OUTPUT4 file, is truncated or damaged, or holds
            what this reader cannot read (complex, sparse layout), naming file, byte and value.
    """
    path = Path(path)
    where = str(path)
    data = path.read_bytes()
    records, order = _records(data, where)
    matrices: dict[str, np.ndarray] = {}
    index = 0
    while index < len(records):
        offset, header = records[index]
        if len(header) != 24:
            raise FEDataError(f'{where}: record at byte {offset} has {len(header)} bytes where '
                              'a matrix header (24 bytes) was expected')
        ncol, nrow, form, kind = struct.unpack_from(order + '4i', header)
        name = header[16:24].decode('ascii', errors='replace').strip().upper()
        label = f'{where}: matrix {name!r}'
        if nrow < 0:
            raise FEDataError(f'{label}: sparse ("bigmat") column layout (nrow {nrow}) is not '
                              'read; write it with OUTPUT4 in the default (non-sparse) layout')
        if kind not in _TYPES:
            raise FEDataError(f'{label}: type {kind} is not read (expected 1 real single or '
                              '2 real double; 3, 4 are complex)')
        if ncol <= 0 or nrow <= 0:
            raise FEDataError(f'{label}: size {nrow} x {ncol}, expected positive')
        dtype, words = _TYPES[kind]
        matrix = np.zeros((nrow, ncol))
        index += 1
        while True:
            if index >= len(records):
                raise FEDataError(f'{label}: the file ends before its end-of-matrix record '
                                  f'(column {ncol + 1})')
            offset, record = records[index]
            index += 1
            if len(record) < 12:
                raise FEDataError(f'{label}: record at byte {offset} has {len(record)} bytes, '
                                  'expected a column record (icol, irow, nw, values)')
            icol, irow, nw = struct.unpack_from(order + '3i', record)
            if icol == ncol + 1:
                break
            if not 1 <= icol <= ncol:
                raise FEDataError(f'{label}: column {icol} at byte {offset}, expected 1..{ncol}'
                                  f' or {ncol + 1} (end of matrix)')
            if irow <= 0:
                raise FEDataError(f'{label}: column {icol} starts at row {irow} (sparse string '
                                  'layout), which this reader does not read')
            count = nw // words
            if nw % words or len(record) != 12 + 4 * nw or irow - 1 + count > nrow:
                raise FEDataError(f'{label}: column {icol} at byte {offset}: {nw} words from '
                                  f'row {irow} in a record of {len(record)} bytes, for '
                                  f'{nrow} rows of type {kind}')
            values = np.frombuffer(record, dtype=order + dtype, count=count, offset=12)
            matrix[irow - 1:irow - 1 + count, icol - 1] = values
        if not np.all(np.isfinite(matrix)):
            raise FEDataError(f'{label}: non-finite values')
        matrices[name] = matrix
    return matrices


def write_output4(path: Path, matrices: dict[str, np.ndarray], order: str = '<') -> None:
    """Write real matrices as a binary OUTPUT4 file (type 2, real double; all-zero columns
    left out, as NASTRAN does). For tests and for users who build a mass matrix elsewhere."""
    chunks = []

    def record(payload: bytes) -> None:
        frame = struct.pack(order + 'i', len(payload))
        chunks.append(frame + payload + frame)

    for name, matrix in matrices.items():
        matrix = np.asarray(matrix, dtype=float)
        nrow, ncol = matrix.shape
        record(struct.pack(order + '4i', ncol, nrow, 6 if nrow == ncol else 2, 2)
               + name.upper()[:8].ljust(8).encode('ascii'))
        for col in range(ncol):
            nonzero = np.flatnonzero(matrix[:, col])
            if nonzero.size == 0:
                continue
            first, last = int(nonzero[0]), int(nonzero[-1])
            values = matrix[first:last + 1, col].astype(order + 'f8')
            record(struct.pack(order + '3i', col + 1, first + 1, 2 * values.size)
                   + values.tobytes())
        record(struct.pack(order + '3i', ncol + 1, 1, 2) + struct.pack(order + 'd', 0.0))
    Path(path).write_bytes(b''.join(chunks))
