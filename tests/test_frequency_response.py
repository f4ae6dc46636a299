"""End to end: apparatus 1 driven by a torque chirp through the distributed system, recorded,
and its transfer function estimated from the bag (paper Fig. 7): the anti-resonance at
4.54 rad/s and the resonance at 7.05 rad/s, each within 2 %, and the magnitude away from them
against the analytic Eq. 20."""

import numpy as np
import scipy.signal

from apcs_bags.bag import read_messages
from apcs_bags.frequency import estimate, extrema
from launching import REPO, launch

I_E, W_E, OMEGA_E = 0.293, 4.54, 0.414      # Table 1
SYSTEM = REPO / 'ros2_ws/config/systems/apparatus1_chirp.yaml'


def synthetic(duration=290.0, rate=100.0):
    """The chirp and the analytic rate response, without ROS: checks the estimator alone."""
    t = np.arange(0, duration, 1 / rate)
    u = 0.02 * scipy.signal.chirp(t, 0.1, duration, 2.5)
    num = [1.0, 0.0, W_E ** 2, 0.0]                     # s (s^2 + w^2): rate output
    den = np.polymul([I_E, 0.0, 0.0], [1 - OMEGA_E ** 2 / I_E, 0.0, W_E ** 2])
    _, y, _ = scipy.signal.lsim((num, den), u, t)
    return u, y


def test_the_estimator_finds_the_analytic_poles_and_zeros_of_a_simulated_chirp():
    u, y = synthetic()
    peaks, dips = extrema(estimate(u, y, 100.0, segment=16384), (0.3, 2.0))
    coupled = W_E / np.sqrt(1 - OMEGA_E ** 2 / I_E)
    np.testing.assert_allclose(2 * np.pi * np.array(dips), [W_E], rtol=0.02)
    np.testing.assert_allclose(2 * np.pi * np.array(peaks), [coupled], rtol=0.02)


def test_apparatus1_chirp_through_the_distributed_system_shows_the_paper_frequencies(tmp_path):
    run = launch(SYSTEM, '--duration', '290', record=tmp_path / 'bag', timeout=300)
    assert run.returncode == 0, run.output[-3000:]
    torque, rate = [], []
    for topic, _, msg in read_messages(tmp_path / 'bag', ['/apcs/disturbance/torque',
                                                           '/apcs/truth/rate']):
        (torque if topic.endswith('torque') else rate).append(msg.vector.z)
    assert len(torque) == len(rate) == 29001
    response = estimate(np.array(torque), np.array(rate), 100.0, segment=16384)
    peaks, dips = extrema(response, (0.3, 2.0))
    assert len(peaks) == 1 and len(dips) == 1, (peaks, dips)
    np.testing.assert_allclose(2 * np.pi * dips[0], 4.54, rtol=0.02)
    np.testing.assert_allclose(2 * np.pi * peaks[0], 7.05, rtol=0.02)
    # away from the resonances the estimate follows Eq. 20 (times s for the rate)
    for hz in (0.4, 0.95, 1.6):
        s = 2j * np.pi * hz
        analytic = s * (s * s + W_E ** 2) / (I_E * s * s * ((1 - OMEGA_E ** 2 / I_E) * s * s
                                                              + W_E ** 2))
        k = int(np.argmin(np.abs(response.frequency - hz)))
        np.testing.assert_allclose(abs(response.response[k]), abs(analytic), rtol=0.15)
