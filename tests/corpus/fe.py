"""Bad FE input files of apcs-fe: NASA 42 Flex and Node files, CalculiX job files (.dat,
.frd, .inp), NASTRAN decks, OP2 and OUTPUT4 files: empty, cut short, binary junk, not UTF-8,
NaN or inf in a field, counts that cannot be, a folder where a file is expected, a text file
where a binary one is. Each case damages one file of a valid import (a Flex file written by
the project's writer, the hand-written ccx output of tests/test_calculix.py, a pyNastran deck
of tests/fe_decks.py), so that it tests one fault; no solver runs. The readers' own tests
(test_flex42.py, test_calculix.py, test_nastran.py) cover the field-by-field faults; these are
the whole-file ones, through the command line."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from badinput import case

JUNK = bytes(range(256)) * 8                 # every byte value: no text encoding, no format
PLACE = ['--origin', '0', '0', '0', '--name', 'boom']


def _flex(folder: Path) -> Path:
    """A valid 42 Flex file: three modes of an L-shaped tube cantilever."""
    from test_fe_cli_inputs import flex_file
    return flex_file(folder)[0]


def _flex_case(damage):
    """argv of import-flex42 on the valid Flex file after ``damage(lines) -> text|bytes``."""
    def build(folder: Path) -> list[str]:
        path = _flex(folder)
        damaged = damage(path.read_text().splitlines())
        if isinstance(damaged, bytes):
            path.write_bytes(damaged)
        else:
            path.write_text(damaged)
        return ['import-flex42', str(path), *PLACE, '--mass', '2.0']
    return build


def _replaced(old: str, new: str):
    """lines -> text with the first ``old`` replaced by ``new``."""
    def damage(lines):
        text = '\n'.join(lines) + '\n'
        assert old in text, old
        return text.replace(old, new, 1)
    return damage


def _substituted(pattern: str, new: str):
    """lines -> text with the first match of ``pattern`` replaced by ``new`` (a pattern, not
    the digits: the last digits of a computed value differ between SciPy versions)."""
    def damage(lines):
        text = '\n'.join(lines) + '\n'
        damaged, count = re.subn(pattern, new, text, count=1, flags=re.M)
        assert count == 1, pattern
        return damaged
    return damage


def _job(folder: Path, dat=None, frd=None, inp=None) -> Path:
    """The hand-written ccx job of tests/test_calculix.py, a file replaced where given."""
    from test_calculix import DAT, FRD_MODES, FRD_NODES, INP, frd_text
    job = folder / 'beam'
    for suffix, text, given in (('.dat', DAT, dat), ('.frd', frd_text(FRD_NODES, FRD_MODES),
                                                     frd), ('.inp', INP, inp)):
        content = text if given is None else (given(text) if callable(given) else given)
        path = job.with_suffix(suffix)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
    return job


def _ccx_case(**files):
    def build(folder: Path) -> list[str]:
        return ['import-ccx', str(_job(folder, **files)), *PLACE]
    return build


def _deck(folder: Path) -> Path:
    from fe_decks import nastran_plate_deck
    return nastran_plate_deck(folder / 'plate.bdf', nx=2, ny=1, modes=2)[0]


def _nastran_case(deck=None, op2=None):
    """import-nastran on a valid plate deck with a damaged deck or OP2 (the deck is read
    first: a damaged deck is reported before the junk OP2 given with it; an OUTPUT4 mass
    file is read after a valid OP2 only, which needs a solver: test_nastran.py has them)."""
    def build(folder: Path) -> list[str]:
        path = _deck(folder)
        if deck is not None:
            path.write_bytes(deck(path.read_bytes()))
        op2_path = folder / 'plate.op2'
        op2_path.write_bytes(op2 if op2 is not None else JUNK)
        return ['import-nastran', str(path), str(op2_path), '--interface', '1', *PLACE]
    return build


CASES = []


def add(id_, argv, *names, **options):
    CASES.append(case(f'fe/{id_}', 'apcs-fe', argv, *names, **options))


# -- NASA 42 Flex and Node files --------------------------------------------------------------
add('flex-empty', _flex_case(lambda lines: ''), 'Flex_tube.txt', 'empty')
add('flex-binary-junk', _flex_case(lambda lines: JUNK), 'Flex_tube.txt')
add('flex-latin1', _flex_case(lambda lines: ('\n'.join(lines) + '\n').replace(
    'tube ', 'tub\u00e9').encode('latin-1')), 'Flex_tube.txt', 'UTF-8')
add('flex-cut-after-the-title', _flex_case(lambda lines: lines[0] + '\n'), 'Flex_tube.txt',
    'truncated')
add('flex-cut-mid-number', _flex_case(lambda lines: (lambda t: t[:re.search(
    r'1745\d\.\d', t).start() + 5])('\n'.join(lines))), 'Flex_tube.txt', 'truncated')
add('flex-nan-stiffness', _flex_case(_substituted(r'^(0  0  )1\d{4}\.\d+', r'\1nan')),
    'Flex_tube.txt', 'nan')
add('flex-inf-mass', _flex_case(_replaced('0  0  1.0 ', '0  0  inf ')), 'Flex_tube.txt', 'inf')
add('flex-nan-pf', _flex_case(_substituted(r'-1\.36\d+', 'NaN')), 'Flex_tube.txt',
    'NaN')
add('flex-mode-count-huge', _flex_case(_replaced('\n3 ', '\n999999999 ')), 'Flex_tube.txt',
    'mode 3')
add('flex-mode-count-text', _flex_case(_replaced('\n3 ', '\nthree ')), 'Flex_tube.txt', 'three')
add('flex-nul-bytes', _flex_case(lambda lines: ('\n'.join(lines) + '\n').replace(
    '! Description', '\x00\x00').encode()), 'Flex_tube.txt')
add('flex-is-a-folder', ['import-flex42', '.', *PLACE], 'argument flex', 'directory')


def _nodes_case(content):
    def build(folder: Path) -> list[str]:
        nodes = folder / 'Nodes_tube.txt'
        nodes.write_bytes(content) if isinstance(content, bytes) else nodes.write_text(content)
        return ['import-flex42', str(_flex(folder)), *PLACE, '--mass', '2.0', '--nodes',
                str(nodes)]
    return build


add('nodes-empty', _nodes_case(''), 'Nodes_tube.txt')
add('nodes-binary-junk', _nodes_case(JUNK), 'Nodes_tube.txt')


def _node_mass_case(array):
    def build(folder: Path) -> list[str]:
        path = folder / 'mass.npy'
        np.save(path, array, allow_pickle=True)
        return ['import-flex42', str(_flex(folder)), *PLACE, '--mass', '2.0',
                '--node-mass-matrix', str(path)]
    return build


add('node-mass-matrix-nan', _node_mass_case(np.full((24, 24), np.nan)), '--node-mass-matrix',
    'mass.npy')
add('node-mass-matrix-not-square', _node_mass_case(np.ones((6, 5))), 'mass.npy')
add('node-mass-matrix-pickled-objects', _node_mass_case(np.array([{'m': 1}], dtype=object)),
    'mass.npy')

# -- CalculiX job files -----------------------------------------------------------------------
add('ccx-dat-empty', _ccx_case(dat=''), 'beam.dat')
add('ccx-dat-binary-junk', _ccx_case(dat=JUNK), 'beam.dat')
add('ccx-dat-cut-in-the-eigenvalues', _ccx_case(dat=lambda t: t[:t.index('2   0.11')]),
    'beam.dat')
add('ccx-dat-nan-eigenvalue', _ccx_case(dat=lambda t: t.replace('0.2834781E+04', 'NaN', 1)),
    'beam.dat', 'NaN')
add('ccx-dat-inf-participation', _ccx_case(dat=lambda t: t.replace('0.9753872E+00', 'Inf', 1)),
    'beam.dat', 'Inf')
add('ccx-dat-missing', lambda f: ['import-ccx', str(f / 'nojob'), *PLACE], 'nojob.dat')
add('ccx-dat-is-a-folder', lambda f: (f / 'beam.dat').mkdir() or ['import-ccx', str(f / 'beam'),
                                                                  *PLACE], 'beam.dat', 'folder')
add('ccx-frd-empty', _ccx_case(frd=''), 'beam.frd')
add('ccx-frd-binary-junk', _ccx_case(frd=JUNK), 'beam.frd')
add('ccx-frd-nan-displacement', _ccx_case(frd=lambda t: t.replace('1.60565E+00', '        NaN')),
    'beam.frd', 'NaN')
add('ccx-inp-binary-junk', _ccx_case(inp=JUNK), 'beam.inp')
add('ccx-inp-nan-mass', _ccx_case(inp=lambda t: t.replace('*MASS, ELSET=PM1\n0.5',
                                                          '*MASS, ELSET=PM1\nnan')),
    'beam.inp', 'nan')

# -- NASTRAN deck, OP2, OUTPUT4 ---------------------------------------------------------------
add('nastran-op2-text', _nastran_case(op2=b'this is not an op2 file\n' * 20), 'plate.op2')
add('nastran-op2-empty', _nastran_case(op2=b''), 'plate.op2')
add('nastran-op2-binary-junk', _nastran_case(op2=JUNK), 'plate.op2')
add('nastran-deck-empty', _nastran_case(deck=lambda data: b''), 'plate.bdf')
add('nastran-deck-binary-junk', _nastran_case(deck=lambda data: JUNK), 'plate.bdf')
add('nastran-deck-cut-mid-card', _nastran_case(deck=lambda data: data[:len(data) // 2]),
    'plate.bdf')
add('nastran-deck-nan-coordinate', _nastran_case(
    deck=lambda data: data.replace(b'GRID*', b'GRID*', 1).replace(
        data[data.index(b'GRID*'):].split(b'\n')[0],
        data[data.index(b'GRID*'):].split(b'\n')[0][:40] + b'NaN'.rjust(16), 1)),
    'plate.bdf')
add('nastran-deck-without-grids', _nastran_case(
    deck=lambda data: b'\n'.join(line for line in data.split(b'\n')
                                 if not line.startswith((b'GRID', b'*')))), 'plate.bdf')
