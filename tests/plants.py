"""Plant mappings built in code for the tests (independent of the shipped plant files)."""

from __future__ import annotations

import copy

import numpy as np
import scipy.linalg

from apcs_dynamics.modal import lumped_mass_matrix

REPO_PLANTS = __import__('pathlib').Path(__file__).resolve().parents[1] / 'ros2_ws/config/plants'


def q(value, unit, source='test value'):
    """A quantity mapping."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    return {'value': value, 'unit': unit, 'source': source}


def _rotation(rng):
    matrix, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    if np.linalg.det(matrix) < 0:
        matrix[:, 0] *= -1
    return matrix


def spacecraft(seed=0, translation=False, wheels=True, damping=0.005, zero_damping=False):
    """A three-axis spacecraft: two appendages, a boom with a two-axis subreflector.

    Mass properties are generous so the mass matrix is safely positive definite.
    """
    rng = np.random.default_rng(seed)
    zeta = 0.0 if zero_damping else damping
    dofs = ['rx', 'ry', 'rz'] + (['tx', 'ty', 'tz'] if translation else [])
    inertia = np.diag([2600.0, 1900.0, 2300.0])
    inertia[0, 1] = inertia[1, 0] = 40.0
    body = {'dofs': dofs, 'mass': q(2000.0, 'kg'), 'center_of_mass': q([0.05, -0.02, 0.1], 'm'),
            'inertia': q(inertia, 'kg m^2')}
    if wheels:
        body['wheels'] = {'momentum': q([0.0, 0.0, 0.0], 'N m s')}
    appendages = []
    for k, (name, count) in enumerate((('reflector', 3), ('paddle', 2))):
        appendages.append({
            'name': name, 'kind': 'reflector' if k == 0 else 'paddle',
            'origin': q(rng.uniform(-2, 2, 3), 'm'), 'dcm_BA': q(_rotation(rng), '1'),
            'mass': q(30.0, 'kg'),
            'frequencies': q(np.sort(rng.uniform(1.0, 25.0, count)), 'rad/s'),
            'damping': q([zeta] * count, '1'),
            'P': q(rng.uniform(-1.5, 1.5, (3, count)), 'kg^0.5'),
            'H': q(rng.uniform(-3.0, 3.0, (3, count)), 'kg^0.5 m'),
            'beam_sensitivity': q(rng.uniform(-1e-3, 1e-3, (2, count)), 'kg^-0.5 m^-1'),
        })
    sub = {
        'name': 'boom',
        'axes': [
            {'name': 'apm_az', 'axis': q([1.0, 0.0, 0.0], '1'),
             'displacement_direction': q([0.0, 1.0, 0.0], '1')},
            {'name': 'apm_el', 'axis': q([0.0, 1.0, 0.0], '1'),
             'displacement_direction': q([1.0, 0.0, 0.0], '1')},
        ],
        'boom': {
            'origin': q([0.5, 0.3, 1.4], 'm'), 'dcm_BA': q(_rotation(rng), '1'),
            'frequencies': q([6.0, 7.5], 'rad/s'), 'damping': q([zeta, zeta], '1'),
            'P': q(rng.uniform(-2, 2, (3, 2)), 'kg^0.5'),
            'H': q(rng.uniform(-3, 3, (3, 2)), 'kg^0.5 m'),
            'tip_position': q([0.0, 0.0, 2.0], 'm'),
            'tip_translation': q(rng.uniform(-0.1, 0.1, (3, 2)), 'kg^-0.5'),
            'tip_rotation': q(rng.uniform(-0.2, 0.2, (3, 2)), 'kg^-0.5 m^-1'),
        },
        'mass': q(4.0, 'kg'), 'center_of_mass': q([0.01, -0.02, 0.03], 'm'),
        'inertia': q([[0.15, 0.01, 0.0], [0.01, 0.12, 0.0], [0.0, 0.0, 0.2]], 'kg m^2'),
        'bearing_stiffness': q([2.0, 3.0], 'N m/rad'),
        'bearing_damping': q([0.0, 0.0] if zero_damping else [0.01, 0.01], 'N m s/rad'),
        'drive_ratio': q([[0.3, 0.0], [0.0, 0.3]], '1'), 'gamma': q(0.4, 'rad/m'),
    }
    return {'apcs_plant': 1, 'name': f'test_spacecraft_{seed}', 'description': 'test plant',
            'body': body, 'appendages': appendages, 'subreflector': sub}


def modified(data, path, value):
    """A deep copy of ``data`` with the item at ``path`` (list of keys/indices) replaced; a
    value of ``DELETE`` removes it."""
    out = copy.deepcopy(data)
    target = out
    for key in path[:-1]:
        target = target[key]
    if value is DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return out


DELETE = object()


def random_fe_model(seed, nodes=7, modes=5, lumped=True):
    """A random cantilevered structure: node 0 is the interface (all six DOFs fixed)."""
    rng = np.random.default_rng(seed)
    coordinates = rng.uniform(-3.0, 3.0, (nodes, 3))
    size = 6 * nodes
    if lumped:
        inertia = np.array([np.diag(rng.uniform(0.1, 2.0, 3)) for _ in range(nodes)])
        mass_matrix = lumped_mass_matrix(rng.uniform(0.5, 5.0, nodes), inertia)
    else:
        factor = rng.standard_normal((size, size))
        mass_matrix = factor @ factor.T / size + np.eye(size)
    factor = rng.standard_normal((size, size))
    stiffness = factor @ factor.T + size * np.eye(size)
    free = np.arange(6, size)
    values, vectors = scipy.linalg.eigh(stiffness[np.ix_(free, free)],
                                        mass_matrix[np.ix_(free, free)])
    shapes = np.zeros((size, modes))
    shapes[free] = vectors[:, :modes]   # eigh returns M-normalised vectors
    return coordinates, mass_matrix, shapes, np.sqrt(values[:modes])
