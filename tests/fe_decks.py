"""FE decks the tests write: a user's CalculiX plate, NASTRAN (MYSTRAN) beams and plates.

Each deck is written by the test that needs it, so that no binary fixture is kept."""

from __future__ import annotations

import numpy as np


def ccx_plate_deck(path, totals=True):
    """A cantilever aluminium plate, 1 m x 0.5 m x 2 mm, S8R shells, clamped along x = 0:
    a user's own CalculiX model (shell elements, not written by apcs)."""
    nx, ny, length, width, thickness = 10, 5, 1.0, 0.5, 0.002
    grid, lines = {}, ['*NODE']
    for i in range(2 * nx + 1):
        for j in range(2 * ny + 1):
            if i % 2 and j % 2:
                continue
            grid[i, j] = len(grid) + 1
            lines.append(f'{grid[i, j]}, {length * i / (2 * nx)}, {width * j / (2 * ny)}, 0.0')
    lines.append('*ELEMENT, TYPE=S8R, ELSET=PLATE')
    for e, (i, j) in enumerate(((i, j) for i in range(nx) for j in range(ny)), start=1):
        a, b = 2 * i, 2 * j
        corners = [grid[a, b], grid[a + 2, b], grid[a + 2, b + 2], grid[a, b + 2],
                   grid[a + 1, b], grid[a + 2, b + 1], grid[a + 1, b + 2], grid[a, b + 1]]
        lines.append(f'{e}, ' + ', '.join(map(str, corners)))
    lines += ['*NSET, NSET=ROOT'] + [str(grid[0, j]) for j in range(2 * ny + 1)]
    lines += ['*MATERIAL, NAME=AL', '*ELASTIC', '70e9, 0.33', '*DENSITY', '2700.',
              '*SHELL SECTION, ELSET=PLATE, MATERIAL=AL', str(thickness),
              '*BOUNDARY', 'ROOT, 1, 6', '*STEP', '*FREQUENCY', '6', '*NODE FILE', 'U',
              '*EL PRINT, ELSET=PLATE' + (', TOTALS=ONLY' if totals else ''), 'EMAS',
              '*END STEP']
    path.write_text('\n'.join(lines) + '\n')
    return path


#: the NASTRAN plate: aluminium, 1 m along x, 0.5 m along y, 2 mm thick, clamped along x = 0
PLATE = {'length': 1.0, 'width': 0.5, 'thickness': 0.002, 'E': 70e9, 'nu': 0.33, 'rho': 2700.0}


def nastran_plate_deck(path, nx=20, ny=10, modes=8, cd=None, norm='MASS',
                       disp='DISP(PRINT,PLOT) = ALL', clamp=True, output4=False):
    """The plate of ``PLATE`` in CQUAD4 shells as a SOL 103 deck (large field, written by
    pyNastran), clamped along x = 0 (SPC1 123456). ``cd``: 'C' puts every grid's output
    frame (CD) in a cylindrical frame about an axis through (0.33, 0.21, 0) along z (MYSTRAN
    18 writes R3 of plate grids as zero in a CD frame whose axis is not along the drilling
    rotation),
    'R' in a rectangular frame turned about z by 30 degrees. Returns (path, root grid ids)."""
    from pyNastran.bdf.bdf import BDF
    from pyNastran.bdf.case_control_deck import CaseControlDeck
    from cpylog import SimpleLogger

    deck = BDF(log=SimpleLogger(level='error'))
    deck.sol = 103
    deck.executive_control_lines = ['SOL 103'] + (
        ['OUTPUT4 MGG,KGG,,,//-1/21'] if output4 else []) + ['CEND']
    deck.case_control_deck = CaseControlDeck(
        ['TITLE = plate', 'ECHO = NONE', 'METHOD = 1'] + (['SPC = 1'] if clamp else [])
        + [disp, 'MEFFMASS = ALL', 'MPFACTOR = ALL'], log=deck.log)
    cid = 0
    if cd == 'C':
        cid = 7
        deck.add_cord2c(cid, [0.33, 0.21, 0.0], [0.33, 0.21, 1.0], [1.0, 0.9, 0.0])
    elif cd == 'R':
        cid = 8
        c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
        deck.add_cord2r(cid, [0.1, 0.0, 0.0], [0.1, 0.0, 1.0], [0.1 + c, s, 0.0])
    grid = {}
    for i in range(nx + 1):
        for j in range(ny + 1):
            grid[i, j] = len(grid) + 1
            deck.add_grid(grid[i, j], [PLATE['length'] * i / nx, PLATE['width'] * j / ny, 0.0],
                          cd=cid)
    eid = 1
    for i in range(nx):
        for j in range(ny):
            deck.add_cquad4(eid, 1, [grid[i, j], grid[i + 1, j], grid[i + 1, j + 1],
                                     grid[i, j + 1]])
            eid += 1
    deck.add_pshell(1, mid1=1, t=PLATE['thickness'], mid2=1, mid3=1)
    deck.add_mat1(1, PLATE['E'], None, PLATE['nu'], rho=PLATE['rho'])
    root = [grid[0, j] for j in range(ny + 1)]
    if clamp:
        deck.add_spc1(1, '123456', root)
    deck.add_eigrl(1, nd=modes, norm=norm)
    deck.add_param('POST', [-1])
    deck.write_bdf(str(path), size=16, is_double=False, enddata=True)
    return path, root
