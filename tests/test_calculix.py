"""CalculiX: deck writer, ccx runs, .dat/.frd readers, import as a ModalSet.

Parser tests run on small hand-written files. The validation tests run ccx 2.20 (Debian's
calculix-ccx; scripts/install-ccx installs it) on frame models and compare with
Euler-Bernoulli analytic results and with ``frame.modal_set``.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from apcs_dynamics.modal import coupling_coefficients, ModalMomenta, skew
from apcs_structures import frame, structures
from apcs_structures.calculix import (MassProperties, import_calculix, read_dat, read_frd,
                                      read_point_masses, run_ccx, write_deck)
from apcs_structures.errors import FEDataError, FEModelError, SolverError
from apcs_structures.frame import Element, FrameModel, Material, PointMass, Section

# skipped where ccx is missing, unless APCS_REQUIRE_CCX is set (CI): then they run and fail
needs_ccx = pytest.mark.skipif(
    shutil.which('ccx') is None and not os.environ.get('APCS_REQUIRE_CCX'),
    reason="ccx not installed; scripts/install-ccx installs Debian's calculix-ccx")

ALUMINIUM = Material(E=70e9, G=70e9 / (2 * 1.33), rho=2700.0, name='aluminium')  # nu 0.33

# ---------------------------------------------------------------------------------------
# hand-written ccx output (the layout ccx 2.20 writes; values of a 1 m steel cantilever)

DAT = """
     E I G E N V A L U E   O U T P U T

 MODE NO    EIGENVALUE                       FREQUENCY
                                     REAL PART            IMAGINARY PART
                           (RAD/TIME)      (CYCLES/TIME     (RAD/TIME)

      1   0.2834781E+04   0.5324266E+02   0.8473832E+01   0.0000000E+00
      2   0.1122245E+05   0.1059361E+03   0.1686025E+02   0.0000000E+00

     P A R T I C I P A T I O N   F A C T O R S

MODE NO.   X-COMPONENT     Y-COMPONENT     Z-COMPONENT     X-ROTATION      Y-ROTATION      Z-ROTATION

      1  -0.7199346E-13   0.1336692E-06   0.9753872E+00   0.1494038E-13  -0.7099831E+00  -0.1200458E-08
      2  -0.4888833E-13   0.9766024E+00   0.1628991E-08  -0.3684826E-08  -0.1196273E-08   0.7102382E+00

     E F F E C T I V E   M O D A L   M A S S

MODE NO.   X-COMPONENT     Y-COMPONENT     Z-COMPONENT     X-ROTATION      Y-ROTATION      Z-ROTATION

      1   0.5183059E-26   0.1786744E-13   0.9513801E+00   0.2232149E-27   0.5040761E+00   0.1441100E-17
      2   0.2390069E-26   0.9537523E+00   0.2653612E-17   0.1357794E-16   0.1431068E-17   0.5044384E+00
TOTAL     0.7573128E-26   0.9537523E+00   0.9513801E+00   0.1357794E-16   0.5040761E+00   0.5044384E+00

     T O T A L   E F F E C T I V E   M A S S

MODE NO.   X-COMPONENT     Y-COMPONENT     Z-COMPONENT     X-ROTATION      Y-ROTATION      Z-ROTATION

          0.1527259E+01   0.1540741E+01   0.1531111E+01   0.6403704E-04   0.5200128E+00   0.5200510E+00


                    E I G E N V A L U E    N U M B E R     1


 total mass for set BEAMS and time  0.1000000E+01

        1.560000E+00

 total mass moment of inertia (xx,yy,zz,xy,xz,yz) for set BEAMS and time  0.1000000E+01

        5.200000E-01  5.200000E-05  1.300000E-05  0.000000E+00  0.000000E+00  0.000000E+00

 center of gravity for set BEAMS and time  0.1000000E+01

        5.000000E-01  0.000000E+00  0.000000E+00

 total mass moment of inertia about the center ofgravity (xx,yy,zz,xy,xz,yz) for set BEAMS and time  0.1000000E+01

        1.300000E-01  5.200000E-05  1.300000E-05  0.000000E+00  0.000000E+00  0.000000E+00
"""

INP = """** a cantilever with a tip mass (only what read_point_masses reads)
*NODE, NSET=NFRAME
1, 0.0, 0.0, 0.0
2, 1.0, 0.0, 0.0
*ELEMENT, TYPE=B32R, ELSET=E1
1, 1, 3, 2
*ELEMENT, TYPE=MASS, ELSET=PM1
2, 2
*MASS, ELSET=PM1
0.5
"""


def frd_text(nodes: dict, modes: list[tuple[float, float, dict]]) -> str:
    """An ASCII .frd (long format) with the given nodes {id: xyz} and modes
    [(frequency Hz, generalised mass, {id: displacement})]."""
    out = ['    1C', '    1UPGM               CalculiX',
           f'    2C{len(nodes):30d}{"":37s}1']
    out += [f' -1{n:10d}' + ''.join(f'{v:12.5E}' for v in xyz) for n, xyz in nodes.items()]
    out += [' -3', f'    3C{1:30d}{"":37s}1', ' -1         1   12    0    1',
            ' -2         1         3         2', ' -3']
    for m, (hz, gm, disp) in enumerate(modes, start=1):
        out += [f'    1PSTEP{m:25d}           1           1', f'    1PGM{gm:24.6E}',
                f'    1PMODE{m:25d}',
                f'  100CL  {100 + m:3d}{hz:12.9f}{len(disp):12d}{"":20s} 2{m:5d}MODAL      1',
                ' -4  DISP        4    1', ' -5  D1          1    2    1    0',
                ' -5  D2          1    2    2    0', ' -5  D3          1    2    3    0',
                ' -5  ALL         1    2    0    0    1ALL']
        out += [f' -1{n:10d}' + ''.join(f'{v:12.5E}' for v in u) for n, u in disp.items()]
        out.append(' -3')
    out.append('9999')
    return '\n'.join(out) + '\n'


FRD_NODES = {1: (0.0, 0.0, 0.0), 2: (0.5, 0.0, 0.0), 3: (1.0, 0.0, 0.0)}
FRD_MODES = [(8.473832227, 1.0, {1: (0, 0, 0), 2: (-5.20504e-15, -1.04909e-11, 0.540012),
                                 3: (-7.18826e-14, -2.72912e-09, 1.60565)}),
             (16.86024919, 1.0, {1: (0, 0, 0), 2: (1e-15, 0.5711, 3e-11),
                                 3: (-2e-14, 1.6172, -1e-9)})]


@pytest.fixture
def job(tmp_path: Path) -> Path:
    """A job directory with the hand-written .dat, .frd and .inp."""
    (tmp_path / 'beam.dat').write_text(DAT)
    (tmp_path / 'beam.frd').write_text(frd_text(FRD_NODES, FRD_MODES))
    (tmp_path / 'beam.inp').write_text(INP)
    return tmp_path / 'beam'


def edited(path: Path, old: str, new: str) -> Path:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


# ---------------------------------------------------------------------------------------
# readers on hand-written files

def test_read_dat_gives_eigenvalues_participation_effective_and_emas_totals(job):
    dat = read_dat(job.with_suffix('.dat'))
    np.testing.assert_allclose(dat.eigenvalues, [2834.781, 11222.45])
    np.testing.assert_allclose(dat.frequencies, np.sqrt([2834.781, 11222.45]))
    assert dat.participation.shape == (2, 6)
    np.testing.assert_allclose(dat.participation[0, [2, 4]], [0.9753872, -0.7099831])
    np.testing.assert_allclose(dat.effective_mass[1, 1], 0.9537523)
    np.testing.assert_allclose(dat.total_effective_mass[4], 0.5200128)
    totals = dat.mass_totals['BEAMS']
    assert totals.mass == 1.56
    np.testing.assert_allclose(totals.center_of_mass, [0.5, 0, 0])
    np.testing.assert_allclose(np.diag(totals.second_moment), [0.52, 5.2e-5, 1.3e-5])


def test_read_dat_on_a_file_cut_in_the_participation_factors_names_the_block(job):
    text = DAT.split('      2  -0.4888833E-13')[0]
    job.with_suffix('.dat').write_text(text)
    with pytest.raises(SolverError, match=r'beam\.dat:\d+: participation factors for 1 '
                                          r'modes, expected 2'):
        read_dat(job.with_suffix('.dat'))


def test_read_dat_on_a_garbled_number_names_the_line(job):
    path = edited(job.with_suffix('.dat'), '0.9766024E+00', '0.97x6024E+00')
    line = next(k for k, text in enumerate(path.read_text().splitlines(), start=1)
                if '0.97x6024' in text)
    with pytest.raises(SolverError, match=rf'beam\.dat:{line}: participation factors: '
                                          r"'0.97x6024E\+00' is not a number"):
        read_dat(path)


def test_read_dat_with_a_missing_column_says_how_many_fields_it_expected(job):
    path = edited(job.with_suffix('.dat'), '   0.1628991E-08  -0.3684826E-08', '')
    with pytest.raises(SolverError, match='5 fields, expected mode number and 6 values'):
        read_dat(path)


def test_read_dat_refuses_frequencies_that_are_not_the_root_of_the_eigenvalue(job):
    path = edited(job.with_suffix('.dat'), '0.5324266E+02', '0.5424266E+02')
    with pytest.raises(SolverError, match='mode 1: .* do not agree'):
        read_dat(path)


def test_read_dat_of_a_static_step_says_there_is_no_eigenvalue_output(tmp_path):
    path = tmp_path / 'static.dat'
    path.write_text('\n displacements (vx,vy,vz) for set NALL and time  0.1E+01\n')
    with pytest.raises(SolverError, match='no "E I G E N V A L U E   O U T P U T" block'):
        read_dat(path)


def test_read_frd_gives_nodes_and_the_translations_of_each_mode(job):
    frd = read_frd(job.with_suffix('.frd'))
    np.testing.assert_array_equal(frd.node_ids, [1, 2, 3])
    np.testing.assert_allclose(frd.coordinates[:, 0], [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(frd.modes, [1, 2])
    np.testing.assert_allclose(frd.frequencies_hz, [8.473832227, 16.86024919])
    np.testing.assert_allclose(frd.generalized_mass, [1.0, 1.0])
    assert frd.displacements.shape == (2, 3, 3)
    # fields that run together (-5.20504E-15-1.04909E-11) are split by column
    np.testing.assert_allclose(frd.displacements[0, 1], [-5.20504e-15, -1.04909e-11, 0.540012])
    np.testing.assert_allclose(frd.displacements[1, 2], [-2e-14, 1.6172, -1e-9])


def test_read_frd_without_the_end_record_is_a_truncated_file(job):
    path = job.with_suffix('.frd')
    path.write_text(path.read_text().replace('9999\n', ''))
    with pytest.raises(SolverError, match=r'no 9999 end record .*truncated'):
        read_frd(path)


def test_read_frd_cut_inside_a_result_block_names_the_block(job):
    path = job.with_suffix('.frd')
    lines = path.read_text().splitlines()
    cut = max(k for k, line in enumerate(lines) if line.startswith(' -1         2'))
    path.write_text('\n'.join(lines[:cut]) + '\n')
    with pytest.raises(SolverError, match=r'beam\.frd:\d+: DISP result block has no -3 end '
                                          r'record .*truncated'):
        read_frd(path)


def test_read_frd_with_a_garbled_coordinate_names_the_line(job):
    path = edited(job.with_suffix('.frd'), ' 5.00000E-01', ' 5.0000?E-01')
    with pytest.raises(SolverError, match=r"beam\.frd:5: node coordinates: '5.0000\?E-01'"):
        read_frd(path)


def test_read_point_masses_finds_mass_elements_with_their_node_positions(job):
    masses = read_point_masses(job.with_suffix('.inp'))
    assert len(masses) == 1
    node, position, mass = masses[0]
    assert (node, mass) == (2, 0.5)
    np.testing.assert_allclose(position, [1.0, 0.0, 0.0])


# ---------------------------------------------------------------------------------------
# import on hand-written files

def test_import_takes_p_from_translations_and_moves_h_to_the_named_origin(job):
    modes = import_calculix(job, origin=[1.0, 0.0, 0.0], name='beam', damping=0.005)
    np.testing.assert_allclose(modes.frequencies, np.sqrt([2834.781, 11222.45]))
    np.testing.assert_allclose(modes.P[:, 0], [-0.7199346e-13, 0.1336692e-06, 0.9753872])
    # about the tip (1, 0, 0): H = H_0 - (O x) P; by hand: H_y = -0.7099831 + 0.9753872,
    # H_z = 0.7102382 - 0.9766024
    np.testing.assert_allclose(modes.H[1, 0], 0.2654041, atol=1e-7)
    np.testing.assert_allclose(modes.H[2, 1], -0.2663642, atol=1e-7)
    np.testing.assert_allclose(modes.damping, [0.005, 0.005])
    assert modes.origin.tolist() == [1.0, 0.0, 0.0]
    assert modes.extra['translations'].shape == (2, 3, 3)


def test_import_adds_the_decks_mass_elements_to_the_emas_totals(job):
    modes = import_calculix(job, origin=[1.0, 0.0, 0.0], name='beam')
    # rod 1.56 kg on 0 <= x <= 1 plus 0.5 kg at the tip, inertia about the tip: m L^2 / 3
    assert modes.mass == pytest.approx(2.06)
    np.testing.assert_allclose(modes.center_of_mass, [(0.78 + 0.5) / 2.06, 0, 0])
    np.testing.assert_allclose(np.diag(modes.inertia), [6.5e-5, 0.52 + 1.3e-5, 0.52 + 5.2e-5])


def test_import_takes_the_mass_properties_given_instead(job):
    given = MassProperties(mass=3.0, center_of_mass=np.array([0.4, 0, 0]),
                           inertia=np.diag([1.0, 2.0, 2.0]))
    modes = import_calculix(job, origin=np.zeros(3), name='beam', mass=given)
    assert modes.mass == 3.0
    np.testing.assert_allclose(modes.inertia, np.diag([1.0, 2.0, 2.0]))


def test_import_reports_rigid_body_modes_of_a_set_that_is_not_clamped(job):
    path = job.with_suffix('.dat')
    edited(path, '      1   0.2834781E+04   0.5324266E+02   0.8473832E+01',
           '      1   0.0000000E+00   0.0000000E+00   0.0000000E+00')
    job.with_suffix('.frd').unlink()
    with pytest.raises(FEDataError, match=r'modes \[1\] have near-zero eigenvalues.*rigid-body '
                                          r'modes, the model is not clamped'):
        import_calculix(job, origin=np.zeros(3), name='beam')
    modes = import_calculix(job, origin=np.zeros(3), name='beam', drop_rigid_modes=True)
    assert modes.mode_count == 1 and modes.extra['dropped_rigid_modes'] == [1]


def test_import_refuses_modes_whose_generalised_mass_is_not_one(job):
    job.with_suffix('.frd').write_text(frd_text(FRD_NODES, [
        (hz, 2.0, disp) for hz, _, disp in FRD_MODES]))
    with pytest.raises(FEDataError, match='generalised masses .* expected 1: modes not '
                                          'mass-normalised'):
        import_calculix(job, origin=np.zeros(3), name='beam')


def test_import_refuses_a_bad_generalised_mass_even_when_another_mode_has_none(job):
    job.with_suffix('.frd').write_text(frd_text(FRD_NODES, [
        (hz, 2.0 if m == 0 else gm, disp) for m, (hz, gm, disp) in enumerate(FRD_MODES)]))
    text = job.with_suffix('.frd').read_text().splitlines()
    cut = [k for k, line in enumerate(text) if line.startswith('    1PGM')][1]
    job.with_suffix('.frd').write_text('\n'.join(text[:cut] + text[cut + 1:]) + '\n')
    with pytest.raises(FEDataError, match=r'generalised masses \[2\.\] for modes \[1\]'):
        import_calculix(job, origin=np.zeros(3), name='beam')


def test_read_frd_on_a_garbled_generalised_mass_names_the_line(job):
    path = edited(job.with_suffix('.frd'), '    1PGM            1.000000E+00',
                  '    1PGM            1.0000x0E+00')
    with pytest.raises(SolverError, match=r"beam\.frd:\d+: parameter record 1PGM: "
                                          r"'1.0000x0E\+00' is not a number"):
        read_frd(path)


@pytest.mark.parametrize('damping, message', [
    (-0.01, r'damping \[-0\.01 -0\.01\], expected ratios in \[0, 1\)'),
    ([0.01, 0.02, 0.03], r'damping \[0\.01, 0\.02, 0\.03\], expected one ratio or one per '
                         r'mode of the \.dat \(2\)')])
def test_import_refuses_damping_that_is_no_ratio_per_mode(job, damping, message):
    with pytest.raises(FEDataError, match=message):
        import_calculix(job, origin=np.zeros(3), name='beam', damping=damping)


def test_import_refuses_participation_beyond_the_total_effective_mass(job):
    edited(job.with_suffix('.dat'), '0.9753872E+00   0.1494038E-13',
           '0.1753872E+01   0.1494038E-13')
    with pytest.raises(FEDataError, match='exceeds the total effective mass'):
        import_calculix(job, origin=np.zeros(3), name='beam')


def test_import_refuses_a_frd_of_another_run(job):
    job.with_suffix('.frd').write_text(frd_text(FRD_NODES, [
        (hz * 1.01, gm, disp) for hz, gm, disp in FRD_MODES]))
    with pytest.raises(FEDataError, match='files of different runs'):
        import_calculix(job, origin=np.zeros(3), name='beam')


# ---------------------------------------------------------------------------------------
# deck writer without ccx

def cantilever(section: Section, length: float = 1.0, count: int = 10, tip: float = 0.0,
               orientation=(0.0, 0.0, 1.0), material: Material = ALUMINIUM) -> FrameModel:
    nodes = np.array([[length * k / count, 0.0, 0.0] for k in range(count + 1)])
    elements = tuple(Element(k, k + 1, section, material, orientation) for k in range(count))
    masses = (PointMass(count, tip),) if tip else ()
    return FrameModel(nodes=nodes, elements=elements, point_masses=masses, fixed=(0,),
                      name='cantilever')


def l_frame(section: Section, shift=(0.0, 0.0, 0.0), tip: float = 0.4,
            per_leg: int = 8) -> FrameModel:
    """Leg a along x (1 m), leg b along y (0.6 m) from its end, clamped at the origin,
    ``tip`` kg at the end of leg b. Leg a has its local y out of the frame's plane
    (orientation z), leg b in it (orientation -x): the two sections are turned differently."""
    leg_a = [[1.0 * k / per_leg, 0.0, 0.0] for k in range(per_leg + 1)]
    leg_b = [[1.0, 0.6 * k / per_leg, 0.0] for k in range(1, per_leg + 1)]
    nodes = np.array(leg_a + leg_b) + np.asarray(shift, dtype=float)
    elements = tuple(Element(k, k + 1, section, ALUMINIUM, (0.0, 0.0, 1.0))
                     for k in range(per_leg))
    elements += tuple(Element(k, k + 1, section, ALUMINIUM, (-1.0, 0.0, 0.0))
                      for k in range(per_leg, 2 * per_leg))
    return FrameModel(nodes=nodes, elements=elements,
                      point_masses=(PointMass(2 * per_leg, tip),), fixed=(0,), name='l_frame')


def test_write_deck_gives_ccx_the_local_y_axis_and_the_thicknesses_along_y_then_z(tmp_path):
    model = cantilever(Section.rect(0.03, 0.012), count=1, orientation=(0.0, 1.0, 1.0))
    deck = write_deck(model, 4, tmp_path / 'deck', subdivisions=1)
    lines = deck.read_text().splitlines()
    k = next(k for k, line in enumerate(lines) if line.startswith('*BEAM SECTION'))
    assert 'SECTION=RECT' in lines[k]
    np.testing.assert_allclose([float(v) for v in lines[k + 1].split(',')], [0.03, 0.012])
    # orientation (0, 1, 1) on an element along x: local y = (0, 1, 1)/sqrt 2
    np.testing.assert_allclose([float(v) for v in lines[k + 2].split(',')],
                               [0.0, 0.5 ** 0.5, 0.5 ** 0.5])
    assert '1, 1, 6' in lines and '*FREQUENCY' in lines and 'EMAS' in lines
    elastic = lines[lines.index('*ELASTIC') + 1]
    np.testing.assert_allclose([float(v) for v in elastic.split(',')], [70e9, 0.33])


def test_write_deck_refuses_point_masses_with_rotary_inertia(tmp_path):
    model = replace(cantilever(Section.pipe(0.02, 0.002)),
                    point_masses=(PointMass(10, 0.5, np.diag([1e-3, 1e-3, 2e-3])),))
    with pytest.raises(FEModelError, match='ccx 2.20 has no rotary inertia'):
        write_deck(model, 4, tmp_path / 'deck')
    deck = write_deck(model, 4, tmp_path / 'deck', ignore_rotary_inertia=True)
    assert '*MASS, ELSET=PM1' in deck.read_text()


def test_write_deck_refuses_a_general_section(tmp_path):
    section = Section(area=1e-4, Iy=1e-9, Iz=2e-9, J=2e-9)
    with pytest.raises(FEModelError, match="shape None; a ccx deck needs 'rect' or 'pipe'"):
        write_deck(cantilever(section), 4, tmp_path / 'deck')


def test_write_deck_refuses_section_properties_that_are_not_the_rectangle_of_its_dims(
        tmp_path):
    section = replace(Section.rect(0.03, 0.012), Iz=1e-8)
    with pytest.raises(FEModelError, match='not those of a solid rectangle'):
        write_deck(cantilever(section), 4, tmp_path / 'deck')


def test_write_deck_refuses_an_e_and_g_without_an_isotropic_poisson_ratio(tmp_path):
    odd = Material(E=70e9, G=10e9, rho=2700.0, name='odd')   # nu = 2.5
    with pytest.raises(FEModelError, match=r'Poisson ratio 2.5 .* outside \(-1, 0.5\)'):
        write_deck(cantilever(Section.pipe(0.02, 0.002), material=odd), 4, tmp_path / 'd')
    deck = write_deck(cantilever(Section.pipe(0.02, 0.002), material=odd), 4,
                      tmp_path / 'd', poisson=0.3)
    assert '7.000000000000e+10, 3.000000000000e-01' in deck.read_text()


def test_run_ccx_without_ccx_says_how_to_install_it(tmp_path):
    deck = write_deck(cantilever(Section.pipe(0.02, 0.002)), 2, tmp_path / 'deck')
    with pytest.raises(SolverError, match='not found on PATH; scripts/install-ccx'):
        run_ccx(deck, ccx='no-such-ccx-here')


# ---------------------------------------------------------------------------------------
# ccx runs

def run(model: FrameModel, count: int, directory: Path, **options) -> Path:
    deck = write_deck(model, count, directory / model.name, **options)
    run_ccx(deck)
    return deck


def assert_momenta_close(ccx, ours, relative: float) -> None:
    """P and H of each mode (sign matched on both together) within ``relative`` of the
    norm of ours."""
    for k in range(ours.mode_count):
        sign = np.sign(np.concatenate([ccx.P[:, k], ccx.H[:, k]])
                       @ np.concatenate([ours.P[:, k], ours.H[:, k]]))
        for mine, theirs in ((ccx.P[:, k], ours.P[:, k]), (ccx.H[:, k], ours.H[:, k])):
            assert np.linalg.norm(sign * mine - theirs) <= relative * np.linalg.norm(theirs), k


def match_modes(reference, other: np.ndarray) -> np.ndarray:
    """Index into ``other`` of the mode nearest in frequency to each reference mode."""
    return np.array([int(np.argmin(np.abs(other - w))) for w in reference])


@needs_ccx
def test_a_cantilever_tube_in_ccx_matches_euler_bernoulli_and_the_frame_model(tmp_path):
    tube = Section.pipe(0.02, 0.002)
    model = cantilever(tube, length=1.0, count=10)
    deck = run(model, 8, tmp_path)
    ccx = import_calculix(deck, origin=np.zeros(3), name='tube')
    ours = frame.modal_set(model, 8)   # pure Euler-Bernoulli
    m_per_length = ALUMINIUM.rho * tube.area
    bending = np.array([1.8751040687, 4.6940911330]) ** 2 * np.sqrt(
        ALUMINIUM.E * tube.Iy / m_per_length)
    torsion = np.pi / 2 * np.sqrt(ALUMINIUM.G * tube.J / (ALUMINIUM.rho * tube.polar))
    # modes: two bending pairs (y, z), then the third pair and torsion. Measured: the first
    # pair 0.12 % above Euler-Bernoulli (Poisson restraint at the clamp), the second 0.83 %
    # below (ccx's bricks have shear deformation and rotary inertia; Timoshenko's estimate
    # for L / r_g = 75 is about -1 %); torsion of the tube 0.001 %.
    np.testing.assert_allclose(ccx.frequencies[[0, 1]], bending[0], rtol=3e-3)
    assert -1.5e-2 < ccx.frequencies[2] / bending[1] - 1.0 < 0.0
    np.testing.assert_allclose(ours.frequencies[[0, 1, 2, 3]], np.repeat(bending, 2),
                               rtol=1e-3)
    k = int(np.argmax(np.abs(ccx.extra['participation_global_origin'][:, 3])))
    assert ccx.frequencies[k] == pytest.approx(torsion, rel=1e-3)
    # against the frame model: the two lowest pairs within 1 % (the third pair, 2.3 % below,
    # is where the frame's Euler-Bernoulli elements lack shear deformation)
    matched = match_modes(ccx.frequencies[:4], ours.frequencies)
    np.testing.assert_allclose(ccx.frequencies[:4], ours.frequencies[matched], rtol=1e-2)
    assert ours.frequencies[match_modes([torsion], ours.frequencies)[0]] == pytest.approx(
        ccx.frequencies[k], rel=2e-3)   # 10 linear torsion elements: +0.1 %
    # each degenerate pair carries the same momentum in y and z (a sum over the pair)
    for pair in ((0, 1), (2, 3)):
        np.testing.assert_allclose(ccx.P[:, pair] @ ccx.P[:, pair].T,
                                   ours.P[:, pair] @ ours.P[:, pair].T, rtol=0, atol=5e-3)
    assert ccx.mass == pytest.approx(m_per_length * 1.0, rel=1e-6)
    assert any('U^T M U = 1' in c for c in ccx.extra['checks'])
    assert any('generalised mass 1' in c for c in ccx.extra['checks'])


@needs_ccx
def test_a_beam_node_clamped_in_translations_only_leaves_rigid_body_modes(tmp_path):
    deck = write_deck(cantilever(Section.pipe(0.02, 0.002)), 4, tmp_path / 'pinned')
    edited(deck, '\n1, 1, 6\n', '\n1, 1, 3\n')
    run_ccx(deck)
    with pytest.raises(FEDataError, match='rigid-body modes, the model is not clamped'):
        import_calculix(deck, origin=np.zeros(3), name='pinned')


def torsion_constant_of_ccx(section: Section, directory: Path) -> float:
    """The St Venant constant that ccx's expanded rectangle behaves as: from the torsion
    mode of a clamped-free bar, w = pi/(2L) sqrt(G J / (rho Ip))."""
    bar = replace(cantilever(section, count=10), name='torsion_bar')
    dat = read_dat(run(bar, 8, directory, subdivisions=8).with_suffix('.dat'))
    k = int(np.argmax(np.abs(dat.participation[:, 3])))
    return (dat.frequencies[k] * 2.0 / np.pi) ** 2 * ALUMINIUM.rho * section.polar \
        / ALUMINIUM.G


@needs_ccx
def test_the_l_frame_with_an_asymmetric_section_and_a_tip_mass_agrees_with_the_frame_model(
        tmp_path):
    section = Section.rect(0.03, 0.012)   # 2.5 : 1, 30 mm along local y
    # ccx's one-brick rectangle is stiffer in torsion than St Venant (Roark's J): measured
    # J x 1.147 (torsion frequency x 1.071) for 2.5 : 1. Give the frame model ccx's J, so
    # that what is compared is the rest.
    j_ccx = torsion_constant_of_ccx(section, tmp_path)
    assert 1.10 < j_ccx / section.J < 1.20
    count, origin = 6, np.array([0.5, 0.2, 0.1])
    deck = run(l_frame(section), count, tmp_path, subdivisions=8)
    ccx = import_calculix(deck, origin=origin, name='l_frame')
    ours = frame.modal_set(l_frame(replace(section, J=j_ccx)), count, origin=origin,
                           rotary_inertia=True)
    # measured (8 B32R per frame element): frequencies within 0.48 %, P within 0.25 %,
    # H within 0.34 % of each mode's norm, shapes within 0.15 % of the largest; ccx's
    # bricks are a little stiffer (Poisson restraint at the clamp and the corner knot)
    np.testing.assert_allclose(ccx.frequencies, ours.frequencies, rtol=1e-2)
    assert_momenta_close(ccx, ours, 2e-2)
    assert ccx.mass == pytest.approx(ours.mass, rel=1e-9)
    np.testing.assert_allclose(ccx.center_of_mass, ours.center_of_mass, atol=1e-9)
    np.testing.assert_allclose(ccx.inertia, ours.inertia, atol=1e-7)
    # mode shapes: ccx's translations at the frame nodes against the frame's
    frd_index = {node: n for n, node in enumerate(ccx.extra['node_ids'])}
    rows = [frd_index[i + 1] for i in range(len(ours.nodes))]
    for k in range(3):
        mine = ccx.extra['translations'][k][rows]
        theirs = ours.shapes[:, k].reshape(-1, 6)[:, 0:3]
        sign = np.sign(np.sum(mine * theirs))
        assert np.abs(sign * mine - theirs).max() <= 1e-2 * np.abs(theirs).max(), k


@needs_ccx
def test_ccx_takes_the_section_thicknesses_along_local_y_then_z(tmp_path):
    """The same L-frame with the section turned a quarter turn (a along local z) has other
    frequencies; ccx agrees with the frame model for each way round, so a deck that swapped
    the ccx 1- and 2-directions would fail here."""
    j_ccx = torsion_constant_of_ccx(Section.rect(0.03, 0.012), tmp_path)
    found = {}
    for label, section in (('flat', Section.rect(0.03, 0.012)),
                           ('turned', Section.rect(0.012, 0.03))):
        model = replace(l_frame(section), name=label)
        ccx = read_dat(run(model, 4, tmp_path, subdivisions=8).with_suffix('.dat'))
        ours = frame.solve_modes(replace(l_frame(replace(section, J=j_ccx)), name=label), 4,
                                 rotary_inertia=True)
        np.testing.assert_allclose(ccx.frequencies, ours.omega, rtol=1e-2)
        found[label] = ccx.frequencies
    assert np.max(np.abs(found['turned'] / found['flat'] - 1.0)) > 0.2


@needs_ccx
def test_moving_the_model_moves_h_by_eq_17_and_the_named_origin_undoes_it(tmp_path):
    section = Section.rect(0.03, 0.012)
    shift = np.array([0.7, -1.2, 2.5])
    still = import_calculix(run(replace(l_frame(section), name='still'), 4, tmp_path),
                            origin=np.zeros(3), name='still')
    moved_model = replace(l_frame(section, shift=shift), name='moved')
    moved = import_calculix(run(moved_model, 4, tmp_path), origin=np.zeros(3), name='moved')
    np.testing.assert_allclose(moved.frequencies, still.frequencies, rtol=1e-6)
    sign = np.sign(np.sum(moved.P * still.P, axis=0))
    # ccx's rotation participation is about the global origin: H_moved = H + (shift x) P
    np.testing.assert_allclose(moved.P * sign, still.P, atol=1e-5)
    np.testing.assert_allclose(moved.H * sign, still.H + skew(shift) @ still.P, atol=1e-5)
    # importing the moved model about the moved origin gives the original H
    about = import_calculix(tmp_path / 'moved', origin=shift, name='moved')
    np.testing.assert_allclose(about.H * sign, still.H, atol=1e-5)
    # and Omega_AR (Eq. 16, body origin at the FE origin) does not depend on O_A
    o_a = np.array([1.0, 0.3, -0.2])
    named = import_calculix(tmp_path / 'still', origin=o_a, name='still')
    omega_ar = coupling_coefficients(ModalMomenta(named.P, named.H), np.eye(3), o_a)[1]
    omega_ar_0 = coupling_coefficients(ModalMomenta(still.P, still.H), np.eye(3),
                                       np.zeros(3))[1]
    np.testing.assert_allclose(omega_ar, omega_ar_0, atol=1e-6)
    assert np.abs(named.H - still.H).max() > 0.1


@needs_ccx
def test_run_ccx_refuses_a_card_ccx_skips_such_as_rotary_inertia(tmp_path):
    model = cantilever(Section.pipe(0.02, 0.002), tip=0.5)
    deck = write_deck(model, 2, tmp_path / 'inertia')
    edited(deck, '*MATERIAL', '*ROTARY INERTIA, ELSET=PM1\n1e-3, 1e-3, 1e-3\n*MATERIAL')
    with pytest.raises(SolverError, match=r'inertia\.inp: ccx failed .*ROTARY ?INERTIA'):
        run_ccx(deck)


@needs_ccx
def test_run_ccx_names_the_deck_and_ccxs_error_lines(tmp_path):
    deck = write_deck(cantilever(Section.pipe(0.02, 0.002)), 2, tmp_path / 'nodensity')
    edited(deck, '*DENSITY\n2.700000000000e+03\n', '')
    with pytest.raises(SolverError, match=r'nodensity\.inp: ccx failed \(exit status \d+\): '
                                          r'\*ERROR in calinput: no density'):
        run_ccx(deck)


@needs_ccx
def test_b31_participation_factors_are_refused(tmp_path):
    model = cantilever(Section.rect(0.03, 0.012), tip=0.2)
    deck = run(model, 3, tmp_path, element_type='B31')
    with pytest.raises(FEDataError, match='total effective mass .* exceeds the mass'):
        import_calculix(deck, origin=np.zeros(3), name='b31')


@needs_ccx
def test_the_two_point_reflector_model_agrees_with_ccx(tmp_path):
    """The ETS-VI main reflector (structures.reflector: CFRP tube ribs, rim, two arms to two
    clamped hinges, the shell mass lumped on the dish nodes) against ccx: measured
    (4 B32R per frame element, 8 modes, 2.7 to 43 Hz) frequencies within 0.62 % (ccx
    stiffer), P within 0.83 %, H within 0.69 % of each mode's norm, ccx run 0.4 s."""
    built = structures.reflector()
    count = 8
    deck = run(built.model, count, tmp_path)
    ccx = import_calculix(deck, origin=built.origin, name='reflector')
    ours = frame.modal_set(built.model, count, origin=built.origin, rotary_inertia=True)
    np.testing.assert_allclose(ccx.frequencies, ours.frequencies, rtol=1e-2)
    assert_momenta_close(ccx, ours, 2e-2)
    assert ccx.mass == pytest.approx(ours.mass, rel=1e-3)
    np.testing.assert_allclose(ccx.inertia, ours.inertia, rtol=0,
                               atol=1e-3 * np.abs(ours.inertia).max())
