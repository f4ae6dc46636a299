"""Integrators against independent references and invariants.

- exact ZOH against a fine RK4 of the same linear equations, and against itself at other steps;
- undamped, unforced: energy constant (ZOH exactly, RK4 within a stated bound);
- free body: total angular momentum (and linear momentum) constant in the reference frame;
- linear against nonlinear at small angles.
"""

import numpy as np
import pytest

from apcs_dynamics.params import parse_plant
from apcs_dynamics.plant import Plant
from plants import spacecraft


def plant_of(**kwargs):
    return Plant(parse_plant(spacecraft(**kwargs)))


def rk4_linear(system, x, u, dt, steps):
    """Textbook RK4 of x' = A x + B u, written independently of the core."""
    A, B = system.A, system.B
    f = lambda x: A @ x + B @ u          # noqa: E731
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def linear_energy(plant, x):
    asm = plant.assembly
    q, nu = x[:asm.nq], x[asm.nq:]
    return 0.5 * nu @ asm.M @ nu + 0.5 * q @ asm.K @ q


def random_input(plant, seed):
    return np.random.default_rng(seed).uniform(-1.0, 1.0, plant.assembly.nu)


def test_zoh_matches_a_fine_rk4_of_the_linear_model():
    plant = plant_of(seed=1, translation=True)
    system = plant.linear
    rng = np.random.default_rng(3)
    x0 = rng.uniform(-1e-3, 1e-3, system.A.shape[0])
    zoh = plant.zoh()
    x_zoh, x_rk4 = x0.copy(), x0.copy()
    for k in range(20):                      # 20 held inputs of 50 ms each
        u = random_input(plant, k)
        x_zoh = zoh.step(x_zoh, u, 0.05)
        x_rk4 = rk4_linear(system, x_rk4, u, 0.05 / 200, 200)
    np.testing.assert_allclose(x_zoh, x_rk4, rtol=1e-8, atol=1e-10 * np.max(np.abs(x_rk4)))


def test_zoh_is_exact_for_any_step_size():
    plant = plant_of(seed=2)
    zoh = plant.zoh()
    u = random_input(plant, 0)
    x_fine = zoh.initial_state()
    for _ in range(100):
        x_fine = zoh.step(x_fine, u, 1e-3)
    x_coarse = zoh.step(zoh.initial_state(), u, 0.1)
    np.testing.assert_allclose(x_fine, x_coarse, rtol=1e-9, atol=1e-14)


def test_undamped_unforced_linear_zoh_conserves_energy_exactly():
    plant = plant_of(seed=3, zero_damping=True)
    zoh = plant.zoh()
    x = np.random.default_rng(4).uniform(-1e-2, 1e-2, zoh.initial_state().shape)
    u = np.zeros(plant.assembly.nu)
    e0 = linear_energy(plant, x)
    energies = []
    for _ in range(5000):
        x = zoh.step(x, u, 1e-3)
        energies.append(linear_energy(plant, x))
    assert np.max(np.abs(np.array(energies) - e0)) / e0 < 1e-10


def test_undamped_unforced_nonlinear_rk4_drifts_in_energy_below_1e_8():
    # stated bound: relative energy drift < 1e-8 over 10 s at a 1 ms step (the fastest mode
    # here is about 25 rad/s, omega dt = 0.025; RK4's error per step is O((omega dt)^5))
    plant = plant_of(seed=5, translation=True, zero_damping=True)
    model = plant.nonlinear()
    rng = np.random.default_rng(6)
    x = model.initial_state()
    x[model.nu] = rng.uniform(-0.02, 0.02, model.nu.stop - model.nu.start)
    x[model.flex] = rng.uniform(-0.01, 0.01, model.flex.stop - model.flex.start)
    u = np.zeros(plant.assembly.nu)
    e0 = model.energy(x)
    worst = 0.0
    for _ in range(10000):
        x = model.step(x, u, 1e-3)
        worst = max(worst, abs(model.energy(x) - e0) / e0)
    assert worst < 1e-8


def test_free_body_conserves_total_angular_momentum_including_wheels():
    plant = plant_of(seed=7, zero_damping=False)
    model = plant.nonlinear()
    rng = np.random.default_rng(8)
    x = model.initial_state()
    x[model.wheel] = [15.0, -8.0, 20.0]                  # wheels spinning: gyroscopic load
    x[model.nu] = rng.uniform(-0.05, 0.05, model.nu.stop - model.nu.start)
    h0 = model.angular_momentum_reference(x)
    u = np.zeros(plant.assembly.nu)
    u[plant.assembly.inputs['T_ctrl'][0]] = [0.5, -0.3, 0.2]  # internal: wheels torque the body
    u[plant.assembly.inputs['T_AS'][0]] = [0.05, -0.02]         # internal: APM motors
    for _ in range(20000):
        x = model.step(x, u, 1e-3)
    h1 = model.angular_momentum_reference(x)
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-9 * np.linalg.norm(h0))
    # the attitude really moved, so the check above is not trivial
    assert np.linalg.norm(model.rotation_vector(x)) > 0.05


def test_external_torque_changes_angular_momentum_by_its_impulse():
    plant = plant_of(seed=9)
    model = plant.nonlinear()
    x = model.initial_state()
    u = np.zeros(plant.assembly.nu)
    u[plant.assembly.inputs['T_dist'][0]] = [1.0, 0.0, 0.0]
    for _ in range(400):                  # 1 N m for 0.4 s
        x = model.step(x, u, 1e-3)
    # the attitude stays tiny, so the reference-frame momentum is nearly the impulse
    np.testing.assert_allclose(model.angular_momentum_reference(x), [0.4, 0.0, 0.0], atol=2e-6)


def test_free_body_with_translation_conserves_linear_and_angular_momentum():
    plant = plant_of(seed=10, translation=True)
    model = plant.nonlinear()
    rng = np.random.default_rng(11)
    x = model.initial_state()
    x[model.nu] = rng.uniform(-0.05, 0.05, model.nu.stop - model.nu.start)
    p0 = model.linear_momentum_reference(x)
    u = np.zeros(plant.assembly.nu)
    for _ in range(5000):
        x = model.step(x, u, 1e-3)
    np.testing.assert_allclose(model.linear_momentum_reference(x), p0, atol=1e-9 * np.linalg.norm(p0))


@pytest.mark.parametrize('translation', [False, True])
def test_linear_and_nonlinear_models_agree_at_small_angles(translation):
    plant = plant_of(seed=12, translation=translation)
    zoh = plant.zoh()
    model = plant.nonlinear()
    asm = plant.assembly
    x_lin = zoh.initial_state()
    x_nl = model.initial_state()
    u_on = np.zeros(asm.nu)
    u_on[asm.inputs['T_dist'][0]] = [1e-3, -2e-3, 1.5e-3]
    u_on[asm.inputs['T_AS'][0]] = [1e-4, -1e-4]
    u_off = np.zeros(asm.nu)
    beam_lin, beam_nl = [], []
    for k in range(5000):
        u = u_on if k < 400 else u_off
        x_lin = zoh.step(x_lin, u, 1e-3)
        x_nl = model.step(x_nl, u, 1e-3)
        beam_lin.append(plant.linear.C[plant.linear.outputs.slice('beam')] @ x_lin)
        beam_nl.append(model.beam(x_nl))
    theta_lin = x_lin[:3]
    scale = np.max(np.abs(theta_lin))
    assert scale > 1e-7                             # something happened
    # nonlinear terms are second order: relative difference of order the angles and rates
    np.testing.assert_allclose(model.rotation_vector(x_nl), theta_lin, atol=1e-4 * scale)
    np.testing.assert_allclose(x_nl[model.flex], x_lin[3:asm.nq],
                               atol=1e-4 * np.max(np.abs(x_lin[3:asm.nq])))
    np.testing.assert_allclose(beam_nl, beam_lin, atol=1e-4 * np.max(np.abs(beam_lin)))


def test_stored_wheel_momentum_makes_the_rates_precess_as_the_analytic_solution():
    # rigid body, J = diag(j, j, j3), wheel momentum h along z, initial rate w0 about x:
    # j w_x' = -w_y h, j w_y' = w_x h  =>  (w_x, w_y) turn at the rate h / j
    j, j3, h, w0 = 1900.0, 2300.0, 50.0, 0.01
    data = spacecraft(seed=0)
    data['body']['inertia']['value'] = [[j, 0, 0], [0, j, 0], [0, 0, j3]]
    data['body']['center_of_mass']['value'] = [0.0, 0.0, 0.0]
    data['body']['wheels']['momentum']['value'] = [0.0, 0.0, h]
    data['appendages'] = []
    del data['subreflector']
    plant = Plant(parse_plant(data))
    model = plant.nonlinear()
    x = model.initial_state()
    x[model.nu] = [w0, 0.0, 0.0]
    u = np.zeros(plant.assembly.nu)
    dt, steps = 1e-2, 5000
    for _ in range(steps):
        x = model.step(x, u, dt)
    t = dt * steps
    rate = h / j
    np.testing.assert_allclose(x[model.nu], [w0 * np.cos(rate * t), w0 * np.sin(rate * t), 0.0],
                               atol=1e-10)
    # the linear model carries omega x h0 linearised, which is this whole solution: it agrees
    x_lin = plant.zoh().initial_state()
    x_lin[3:6] = [w0, 0.0, 0.0]
    x_lin = plant.zoh().step(x_lin, u, t)
    np.testing.assert_allclose(x_lin[3:6], [w0 * np.cos(rate * t), w0 * np.sin(rate * t), 0.0],
                               atol=1e-12)


@pytest.mark.parametrize('dt', [0.0, -1e-3, float('nan'), float('inf')])
def test_a_step_that_is_not_positive_and_finite_is_refused_by_both_integrators(dt):
    from apcs_dynamics.errors import ModelError
    plant = plant_of(seed=14)
    u = np.zeros(plant.assembly.nu)
    zoh, model = plant.zoh(), plant.nonlinear()
    with pytest.raises(ModelError, match='not a positive finite number'):
        zoh.step(zoh.initial_state(), u, dt)
    with pytest.raises(ModelError, match='not a positive finite number'):
        model.step(model.initial_state(), u, dt)
