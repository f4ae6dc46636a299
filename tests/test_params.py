"""Plant files: the shipped ones load; every kind of bad file is rejected with a message
naming the file, the key, the value and what was expected."""

import math

import numpy as np
import pytest
import yaml

from apcs_dynamics.errors import ParameterError
from apcs_dynamics.plant import load_plant
from plants import DELETE, REPO_PLANTS, modified, q, spacecraft


def write(tmp_path, data, name='plant.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def rejected(tmp_path, data, *fragments):
    """Load ``data`` from a file and return the error message, checking its fragments."""
    path = write(tmp_path, data)
    with pytest.raises(ParameterError) as info:
        load_plant(path)
    message = str(info.value)
    assert str(path) in message, message
    for fragment in fragments:
        assert fragment in message, f'{fragment!r} not in {message!r}'
    return message


@pytest.mark.parametrize('name', ['apparatus1.yaml', 'apparatus2.yaml', 'ets6.yaml'])
def test_shipped_plant_files_load(name):
    params = load_plant(REPO_PLANTS / name)
    assert params.name


def test_every_shipped_value_carries_a_unit_and_a_source():
    def walk(node, where):
        if isinstance(node, dict):
            if 'value' in node:
                assert set(node) == {'value', 'unit', 'source'}, where
                assert str(node['source']).strip(), where
                return 1
            return sum(walk(v, f'{where}.{k}') for k, v in node.items())
        if isinstance(node, list):
            return sum(walk(v, f'{where}[{i}]') for i, v in enumerate(node))
        return 0
    for path in sorted(REPO_PLANTS.glob('*.yaml')):
        assert walk(yaml.safe_load(path.read_text()), path.name) > 5


def test_a_valid_test_plant_loads(tmp_path):
    assert load_plant(write(tmp_path, spacecraft())).name == 'test_spacecraft_0'


def test_missing_key_is_named(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['body', 'inertia'], DELETE),
             'body.inertia', 'missing required key')


def test_missing_key_inside_an_appendage_is_named_with_its_index(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['appendages', 1, 'damping'], DELETE),
             'appendages[1].damping', 'missing')


def test_unknown_key_is_rejected_as_a_likely_typo(tmp_path):
    data = modified(spacecraft(), ['body', 'inertai'], q([[1, 0, 0], [0, 1, 0], [0, 0, 1]], 'kg m^2'))
    rejected(tmp_path, data, 'body', "unexpected key(s) ['inertai']")


def test_wrong_shape_is_rejected(tmp_path):
    data = modified(spacecraft(), ['appendages', 0, 'P'], q(np.zeros((3, 2)), 'kg^0.5'))
    rejected(tmp_path, data, 'appendages[0].P', 'shape (3, 2)', 'expected (3, 3)')


def test_ragged_array_is_rejected(tmp_path):
    data = modified(spacecraft(), ['body', 'center_of_mass'], q([[0.0, 1.0], [2.0]], 'm'))
    rejected(tmp_path, data, 'body.center_of_mass', 'not a number or a rectangular array')


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_nan_and_infinite_values_are_rejected(tmp_path, bad):
    data = modified(spacecraft(), ['appendages', 0, 'H'], q([[bad, 0, 0], [0, 0, 0], [0, 0, 0]],
                                                           'kg^0.5 m'))
    rejected(tmp_path, data, 'appendages[0].H', str(bad), 'expected finite numbers')


def test_negative_mass_is_rejected(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['body', 'mass'], q(-5.0, 'kg')),
             'body.mass', '-5', 'expected > 0')


def test_negative_frequency_is_rejected(tmp_path):
    data = modified(spacecraft(), ['appendages', 1, 'frequencies'], q([3.0, -2.0], 'rad/s'))
    rejected(tmp_path, data, 'appendages[1].frequencies', '-2', 'expected > 0')


@pytest.mark.parametrize('zeta, text', [(1.0, 'expected < 1'), (-0.01, 'expected >= 0')])
def test_damping_outside_zero_to_one_is_rejected(tmp_path, zeta, text):
    data = modified(spacecraft(), ['subreflector', 'boom', 'damping'], q([0.01, zeta], '1'))
    rejected(tmp_path, data, 'subreflector.boom.damping', text)


def test_inertia_that_is_not_positive_definite_is_rejected(tmp_path):
    data = modified(spacecraft(), ['body', 'inertia'],
                    q([[1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]], 'kg m^2'))
    rejected(tmp_path, data, 'body.inertia', 'not positive definite', 'smallest eigenvalue')


def test_asymmetric_inertia_is_rejected(tmp_path):
    data = modified(spacecraft(), ['body', 'inertia'],
                    q([[10.0, 1.0, 0], [0, 10.0, 0], [0, 0, 10.0]], 'kg m^2'))
    rejected(tmp_path, data, 'body.inertia', 'not symmetric')


def test_modal_coupling_larger_than_the_body_inertia_is_rejected(tmp_path):
    # Omega_AR Omega_AR^T beyond J makes the assembled mass matrix indefinite
    data = modified(spacecraft(), ['appendages', 0, 'H'], q(np.full((3, 3), 60.0), 'kg^0.5 m'))
    rejected(tmp_path, data, 'mass matrix is not positive definite', 'smallest eigenvalue')


def test_wrong_unit_is_rejected_without_conversion(tmp_path):
    data = modified(spacecraft(), ['appendages', 0, 'frequencies'], q([1.0, 2.0, 3.0], 'Hz'))
    rejected(tmp_path, data, 'appendages[0].frequencies', "unit 'Hz'", "'rad/s'")


def test_unit_spellings_are_normalised(tmp_path):
    data = modified(spacecraft(), ['body', 'inertia', 'unit'], 'kg*m\u00b2')
    assert load_plant(write(tmp_path, data))


def test_value_without_a_source_is_rejected(tmp_path):
    data = modified(spacecraft(), ['body', 'mass', 'source'], '  ')
    rejected(tmp_path, data, 'body.mass', 'non-empty "source"')


def test_drive_axis_that_is_not_a_unit_vector_is_rejected(tmp_path):
    data = modified(spacecraft(), ['subreflector', 'axes', 0, 'axis'], q([1.0, 1.0, 0.0], '1'))
    rejected(tmp_path, data, 'subreflector.axes[0].axis', 'length 1.41421', 'unit vector')


def test_improper_rotation_is_rejected(tmp_path):
    data = modified(spacecraft(), ['appendages', 0, 'dcm_BA'],
                    q(np.diag([1.0, 1.0, -1.0]), '1'))
    rejected(tmp_path, data, 'appendages[0].dcm_BA', 'not a proper rotation')


def test_unknown_body_dof_is_rejected(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['body', 'dofs'], ['rx', 'yaw']),
             'body.dofs', "'yaw'", 'expected a list of distinct names')


def test_duplicate_appendage_names_are_rejected(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['appendages', 1, 'name'], 'reflector'),
             "['reflector']", 'unique')


def test_wrong_schema_version_is_rejected(tmp_path):
    rejected(tmp_path, modified(spacecraft(), ['apcs_plant'], 7), 'apcs_plant', 'expected 1')


def test_fe_modes_that_are_not_mass_normalised_are_rejected(tmp_path):
    data = spacecraft()
    app = data['appendages'][1]
    del app['P'], app['H']
    nodes = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    modes = np.zeros((12, 2))
    modes[7, 0] = 2.0       # node 1 uy; unit modal mass needs 1/sqrt(m) = 0.5
    modes[8, 1] = 0.5
    app['fe'] = {'nodes': q(nodes, 'm'), 'nodal_mass': q([0.0, 4.0], 'kg'),
                 'modes': q(modes, 'kg^-0.5')}
    rejected(tmp_path, data, 'appendages[1].fe', 'not mass-normalised')
    modes[7, 0] = 0.5
    app['fe']['modes'] = q(modes, 'kg^-0.5')
    params = load_plant(write(tmp_path, data))
    np.testing.assert_allclose(params.appendages[1].momenta.P, [[0, 0], [2.0, 0], [0, 2.0]])
    np.testing.assert_allclose(params.appendages[1].momenta.H, [[0, 0], [0, -2.0], [2.0, 0]])


def test_fe_and_coefficients_together_are_ambiguous(tmp_path):
    data = spacecraft()
    data['appendages'][0]['fe'] = {'nodes': q([[0.0, 0.0, 0.0]], 'm')}
    rejected(tmp_path, data, 'appendages[0].fe', 'either P and H or fe')


def test_not_yaml_is_rejected(tmp_path):
    path = tmp_path / 'plant.yaml'
    path.write_text('body: [unclosed\n')
    with pytest.raises(ParameterError, match='not valid YAML') as info:
        load_plant(path)
    assert str(path) in str(info.value)


def test_not_a_mapping_is_rejected(tmp_path):
    path = tmp_path / 'plant.yaml'
    path.write_text('- 1\n- 2\n')
    with pytest.raises(ParameterError, match='expected a mapping at the top level'):
        load_plant(path)


def test_missing_file_is_rejected(tmp_path):
    with pytest.raises(ParameterError, match='no such parameter file'):
        load_plant(tmp_path / 'nothing.yaml')


def test_binary_garbage_is_rejected(tmp_path):
    path = tmp_path / 'plant.yaml'
    path.write_bytes(b'\xff\xfe\x00garbage')
    with pytest.raises(ParameterError, match='not UTF-8'):
        load_plant(path)
