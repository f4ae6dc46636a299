"""apcs-fe on inputs of its own (no plant file): the default placement R of Eq. 16 and a node
mass matrix that cannot be read."""

from __future__ import annotations

import numpy as np
import yaml

from apcs_dynamics.modal import ModalMomenta, coupling_coefficients, modal_momenta
from apcs_structures import cli
from apcs_structures.flex42 import modal_set_to_flex42, write_flex42
from apcs_structures.frame import Element, FrameModel, Material, Section, modal_set

QUARTER_TURN_Z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def flex_file(tmp_path):
    """A 42 Flex file of an L-shaped tube cantilever, 42's body frame = the FE frame."""
    tube = Section.pipe(0.02, 0.002)
    steel = Material(E=210e9, G=81e9, rho=7850.0)
    nodes = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
    model = FrameModel(nodes, tuple(Element(i, i + 1, tube, steel, (0.0, 0.0, 1.0))
                                    for i in range(3)), fixed=(0,), name='tube')
    modes = modal_set(model, 3, damping=0.01)
    path = tmp_path / 'Flex_tube.txt'
    write_flex42(modal_set_to_flex42(modes, include_shapes=False), path)
    return path, modes


def test_without_body_origin_the_fe_origin_sits_at_the_body_origin_turned_by_the_dcm(tmp_path):
    flex, modes = flex_file(tmp_path)
    origin = np.array([1.0, 0.5, 0.0])            # O_A: the tip, in FE coordinates
    out = tmp_path / 'entry.yaml'
    assert cli.main(['import-flex42', str(flex), '--origin', *map(str, origin), '--name', 't',
                     '--mass', '2.0', '--dcm', *map(str, QUARTER_TURN_Z.ravel()),
                     '--out', str(out)]) == 0
    entry = yaml.safe_load(out.read_text())['appendages'][0]
    R = np.array(entry['origin']['value'])
    np.testing.assert_allclose(R, QUARTER_TURN_Z @ origin, atol=1e-15)
    # so the body-frame coupling (Eq. 16) is that of the FE model turned about the body origin
    P, H = np.array(entry['P']['value']), np.array(entry['H']['value'])
    turned = coupling_coefficients(modal_momenta(modes.mass_matrix, modes.shapes, modes.nodes),
                                   QUARTER_TURN_Z, np.zeros(3))
    got = coupling_coefficients(ModalMomenta(P, H), QUARTER_TURN_Z, R)
    for a, b in zip(got, turned):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)


def test_a_node_mass_matrix_that_is_no_npy_array_is_refused_by_file_name(tmp_path, capsys):
    flex, _ = flex_file(tmp_path)
    bad = tmp_path / 'mass.npy'
    bad.write_text('not numpy')
    status = cli.main(['import-flex42', str(flex), '--origin', '0', '0', '0', '--name', 't',
                       '--mass', '2.0', '--node-mass-matrix', str(bad)])
    assert status == 2
    err = capsys.readouterr().err
    assert f'--node-mass-matrix {bad}: cannot read a .npy array' in err
