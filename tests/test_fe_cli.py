"""apcs-fe: FE modal data into plant-file appendages, and appendages out to NASA 42."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
import yaml

from apcs_dynamics.modal import coupling_coefficients
from apcs_dynamics.params import parse_plant
from apcs_dynamics.plant import load_plant
from apcs_structures import cli
from apcs_structures.flex42 import read_flex42
from fe_decks import ccx_plate_deck as _plate_deck
from plants import REPO_PLANTS, spacecraft

ETS6 = REPO_PLANTS / 'ets6.yaml'


def _appendage(path):
    return yaml.safe_load(path.read_text())['appendages'][0]


def test_export_to_42_writes_the_body_frame_coupling_coefficients(tmp_path):
    out = tmp_path / 'Flex_main_reflector.txt'
    assert cli.main(['export-flex42', str(ETS6), '--appendage', 'main_reflector',
                     '--out', str(out)]) == 0
    app = next(a for a in load_plant(ETS6).appendages if a.name == 'main_reflector')
    omega_at, omega_ar = coupling_coefficients(app.momenta, app.dcm_BA, app.origin_B)
    model = read_flex42(out)
    np.testing.assert_allclose(model.Pf, omega_at, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(model.Hf, omega_ar, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.sqrt(np.diag(model.stiffness_matrix)), app.omega, rtol=1e-12)


def test_a_42_export_imported_back_gives_an_appendage_with_the_same_coupling(tmp_path):
    flex = tmp_path / 'Flex.txt'
    cli.main(['export-flex42', str(ETS6), '--appendage', 'paddle_north', '--out', str(flex)])
    original = next(a for a in load_plant(ETS6).appendages if a.name == 'paddle_north')
    entry = tmp_path / 'appendage.yaml'
    # 42's body frame is the spacecraft body frame: import about the body origin, C = E
    assert cli.main(['import-flex42', str(flex), '--origin', '0', '0', '0', '--name', 'north',
                     '--kind', 'paddle', '--mass', str(original.mass),
                     '--out', str(entry)]) == 0
    data = spacecraft()
    data['appendages'] = [_appendage(entry)]
    imported = parse_plant(data).appendages[0]
    want = coupling_coefficients(original.momenta, original.dcm_BA, original.origin_B)
    got = coupling_coefficients(imported.momenta, imported.dcm_BA, imported.origin_B)
    for a, b in zip(want, got):
        np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(imported.omega, original.omega, rtol=1e-12)
    np.testing.assert_allclose(imported.zeta, original.zeta, rtol=1e-12)


@pytest.mark.skipif(shutil.which('ccx') is None and not os.environ.get('APCS_REQUIRE_CCX'),
                    reason="ccx not installed; scripts/install-ccx installs Debian's "
                           'calculix-ccx')
def test_a_calculix_job_becomes_a_plant_appendage_with_its_coupling_about_the_named_origin(
        tmp_path):
    from apcs_structures.calculix import import_calculix, run_ccx, write_deck
    from apcs_structures.frame import Element, FrameModel, Material, Section
    r, t = 0.02, 0.002
    area = np.pi * (r ** 2 - (r - t) ** 2)
    inertia = np.pi / 4 * (r ** 4 - (r - t) ** 4)
    tube = Section(area=area, Iy=inertia, Iz=inertia, J=2 * inertia, shape='pipe', dims=(r, t))
    aluminium = Material(E=70e9, G=70e9 / (2 * 1.33), rho=2700.0)
    nodes = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.2, 0.0], [1.2, 0.2, 0.4]])
    model = FrameModel(nodes=nodes, elements=tuple(
        Element(i, i + 1, tube, aluminium, (0.0, 0.0, 1.0) if i < 2 else (1.0, 0.0, 0.0))
        for i in range(3)), fixed=(0,), name='bent tube')
    deck = write_deck(model, 4, tmp_path / 'tube')
    run_ccx(deck)
    origin = [0.1, -0.2, 0.3]
    entry = tmp_path / 'appendage.yaml'
    assert cli.main(['import-ccx', str(deck), '--origin', *map(str, origin), '--name', 'tube',
                     '--body-origin', '1', '2', '3', '--out', str(entry)]) == 0
    direct = import_calculix(deck, np.array(origin), 'tube', damping=0.005)
    data = spacecraft()
    data['appendages'] = [_appendage(entry)]
    app = parse_plant(data).appendages[0]
    np.testing.assert_allclose(app.momenta.P, direct.P, rtol=1e-12)
    np.testing.assert_allclose(app.momenta.H, direct.H, rtol=1e-12)
    np.testing.assert_allclose(app.origin_B, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(app.omega, direct.frequencies, rtol=1e-12)
    assert 'CalculiX job' in _appendage(entry)['P']['source']


def test_a_dcm_that_is_not_a_rotation_is_refused_by_value(tmp_path, capsys):
    flex = tmp_path / 'Flex.txt'
    cli.main(['export-flex42', str(ETS6), '--appendage', 'paddle_north', '--out', str(flex)])
    status = cli.main(['import-flex42', str(flex), '--origin', '0', '0', '0', '--name', 'x',
                       '--mass', '10', '--dcm', '1', '0', '0', '0', '1', '0', '0', '0', '2'])
    assert status == 2
    assert 'not a rotation matrix' in capsys.readouterr().err


def test_an_unknown_appendage_is_named_with_the_ones_there_are(tmp_path, capsys):
    status = cli.main(['export-flex42', str(ETS6), '--appendage', 'antenna',
                       '--out', str(tmp_path / 'x.txt')])
    assert status == 2
    err = capsys.readouterr().err
    assert "'antenna'" in err and 'main_reflector' in err


def test_a_truncated_flex_file_is_refused_with_its_line(tmp_path, capsys):
    flex = tmp_path / 'Flex.txt'
    cli.main(['export-flex42', str(ETS6), '--appendage', 'paddle_north', '--out', str(flex)])
    lines = flex.read_text().splitlines(keepends=True)
    flex.write_text(''.join(lines[:len(lines) // 2]))
    status = cli.main(['import-flex42', str(flex), '--origin', '0', '0', '0', '--name', 'x',
                       '--mass', '10'])
    assert status == 2
    assert str(flex) in capsys.readouterr().err


needs_ccx = pytest.mark.skipif(
    shutil.which('ccx') is None and not os.environ.get('APCS_REQUIRE_CCX'),
    reason="ccx not installed; scripts/install-ccx installs Debian's calculix-ccx")


@needs_ccx
def test_a_users_shell_model_imports_with_its_mass_and_plate_like_coupling(tmp_path):
    from apcs_structures.calculix import run_ccx
    deck = _plate_deck(tmp_path / 'plate.inp')
    run_ccx(deck)
    entry = tmp_path / 'plate.yaml'
    assert cli.main(['import-ccx', str(deck), '--origin', '0', '0', '0', '--name', 'plate',
                     '--out', str(entry)]) == 0
    data = spacecraft()
    data['appendages'] = [_appendage(entry)]
    app = parse_plant(data).appendages[0]
    assert app.mass == pytest.approx(1.0 * 0.5 * 0.002 * 2700.0, rel=1e-6)
    P, H = app.momenta.P, app.momenta.H
    # the first bending mode of a cantilever carries 61.3 % of its mass (Euler-Bernoulli;
    # a plate of aspect ratio 2 is within a few per cent of it)
    assert P[2, 0] ** 2 / app.mass == pytest.approx(0.6131, rel=0.03)
    # plate-theory frequency of that mode, 1.875^2 / (2 pi L^2) sqrt(D / (rho t)), within 2 %
    D = 70e9 * 0.002 ** 3 / (12 * (1 - 0.33 ** 2))
    f1 = 1.87510 ** 2 / (2 * np.pi) * np.sqrt(D / (2700.0 * 0.002))
    assert app.omega[0] / (2 * np.pi) == pytest.approx(f1, rel=0.02)
    # modes symmetric about the plate's mid-line y = 0.25 m: H_x = y P_z - z P_y = 0.25 P_z
    bending = np.abs(P[2]) > 1e-3
    assert bending.sum() >= 2
    np.testing.assert_allclose(H[0, bending], 0.25 * P[2, bending], rtol=1e-5)


@needs_ccx
def test_a_model_without_mass_totals_is_refused_saying_what_to_add(tmp_path, capsys):
    from apcs_structures.calculix import run_ccx
    deck = _plate_deck(tmp_path / 'plate.inp', totals=False)
    run_ccx(deck)
    assert cli.main(['import-ccx', str(deck), '--origin', '0', '0', '0', '--name', 'p']) == 2
    assert 'TOTALS=ONLY' in capsys.readouterr().err
