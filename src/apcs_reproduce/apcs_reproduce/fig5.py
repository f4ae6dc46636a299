"""Fig. 5 and Eq. 17: the modal angular momentum does not depend on the number of connection
points, nor on the appendage origin.

Models (apcs_structures.structures, frame FE, body-frame coordinates, C = E):

- two-point (paper Fig. 3): the 3.5 m main reflector (hub, 12 CFRP tube ribs, rim ring, two
  deployment arms) with both hinges clamped; its interface-fixed modes give H_inf;
- one-point (paper Fig. 4): the same reflector with hinge A clamped and hinge B tied to A by
  a beam AB whose E and G are the arms' times E_R and G_R (and whose density is 1e-6 of
  theirs: Fig. 5's limit is a massless rigid AB).

Claims:

- ``fig5.convergence``: H of the one-point model about the body origin converges to H_inf for
  every retained mode as E_R = G_R grow (paper: "for all vibration modes"). Modes are matched
  by their MAC against the two-point modes (the node numbering is shared; M of the two-point
  model), signs by the sign of Phi_1^T M Phi_2. Criterion: max over the modes of
  |H - H_inf| / |H_inf| below ``CONVERGED`` at the largest E_R with every MAC above 0.999
  there, and not increasing with E_R over the range where the modes correspond (every matched
  MAC above ``MATCHED``; below it, a soft AB gives other modes and the error compares them).
- ``eq17.origin``: Omega_AR = C H_A + (R x) C P_A of the two-point model is the same whichever
  point is taken for O_A (H_A recomputed from M and Phi about each O_A, not shifted by Eq. 17),
  and also when the model is re-built and re-solved in a turned appendage frame (C != E).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from apcs_dynamics.modal import ModalMomenta, coupling_coefficients
from apcs_structures import structures
from apcs_structures.frame import modal_set, transformed

from .claim import Claim

MODES = 7                       # two-point modes followed (2.7 to 27.8 Hz, none paired)
EXTRA = 3                       # one-point modes solved beyond MODES, for the MAC matching
RATIOS = tuple(10.0 ** np.arange(-2.0, 6.01, 0.5))      # E_R = G_R
QUICK_RATIOS = (1e-2, 1.0, 1e2, 1e4, 1e6)
CONVERGED = 1e-3                # max relative H error at the largest E_R
MATCHED = 0.9                   # MAC above which a one-point mode is the two-point mode
SAME_FRAME = 1e-10              # Eq. 17, same FE solution: round-off only
TURNED_FRAME = 1e-6             # Eq. 17, re-solved in a turned frame (eigenvector round-off)


def sweep(ratios, modes: int = MODES) -> dict:
    """H of the one-point model against H_inf, per E_R and mode (see the module docstring)."""
    two = structures.reflector()
    ref = modal_set(two.model, modes, origin=np.zeros(3), name='two_point')
    norm_inf = np.linalg.norm(ref.H, axis=0)
    rows = []
    for ratio in ratios:
        one = modal_set(structures.reflector_one_point(ratio, ratio).model, modes + EXTRA,
                        origin=np.zeros(3), name='one_point')
        cross = one.shapes.T @ ref.mass_matrix @ ref.shapes
        match = np.argmax(cross ** 2, axis=0)
        picked = cross[match, np.arange(modes)]
        H = one.H[:, match] * np.sign(picked)
        rows.append({'E_R': float(ratio), 'match': match.tolist(),
                     'mac': (picked ** 2).tolist(),
                     'error': (np.linalg.norm(H - ref.H, axis=0) / norm_inf).tolist(),
                     'H': H.tolist(),
                     'frequencies_hz': (one.frequencies[match] / (2 * math.pi)).tolist()})
    return {'ref': ref, 'rows': rows, 'H_inf': ref.H,
            'frequencies_hz': (ref.frequencies / (2 * math.pi)).tolist()}


def origin_independence(modes: int = MODES) -> dict:
    """Omega_AR of the two-point model for several appendage origins O_A (Eq. 17)."""
    two = structures.reflector()
    hinges = two.model.nodes[list(two.model.fixed)]
    origins = {'body origin': np.zeros(3), 'hinge A': hinges[0], 'hinge midpoint': two.origin,
               'dish hub': two.model.nodes[two.groups['hub'][0]],
               'far point': np.array([-7.0, 11.0, 4.5])}
    eye = np.eye(3)
    results = {}
    for label, o in origins.items():
        ms = modal_set(two.model, modes, origin=o)
        results[label] = coupling_coefficients(ModalMomenta(ms.P, ms.H), eye, o)
    reference = results['body origin']
    scale = np.abs(reference[1]).max()
    same = max(np.abs(v[1] - reference[1]).max() for v in results.values()) / scale
    # the appendage in its own frame A: C = C_A^S a turn, O_A = the hinge midpoint, R = its
    # body-frame position; nodes_A = C^T (r_B - R)
    angle = 0.7
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    C = eye + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    R = two.origin
    in_A = transformed(two.model, C.T, -C.T @ R, name='reflector_frame_A')
    ms = modal_set(in_A, modes, origin=np.zeros(3))
    omega_at, omega_ar = coupling_coefficients(ModalMomenta(ms.P, ms.H), C, R)
    sign = np.sign(np.einsum('ik,ik->k', omega_at, reference[0]))
    turned = np.abs(omega_ar * sign - reference[1]).max() / scale
    return {'origins': {k: np.round(v, 6).tolist() for k, v in origins.items()},
            'same_frame': float(same), 'turned_frame': float(turned),
            'Omega_AR': reference[1], 'C': C.tolist()}


def _plot(out: Path, data: dict) -> str:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rows = data['rows']
    ratios = np.array([r['E_R'] for r in rows])
    error = np.array([r['error'] for r in rows])           # (ratios, modes)
    H = np.array([r['H'] for r in rows])                     # (ratios, 3, modes)
    H_inf = data['H_inf']
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 8.0), sharex=True)
    for k in range(H_inf.shape[1]):
        axis = int(np.argmax(np.abs(H_inf[:, k])))
        label = f'mode {k + 1} ({data["frequencies_hz"][k]:.2f} Hz), H_{"xyz"[axis]}'
        line, = top.semilogx(ratios, H[:, axis, k], 'o-', ms=3, label=label)
        top.axhline(H_inf[axis, k], color=line.get_color(), ls=':', lw=1)
        bottom.loglog(ratios, error[:, k], 'o-', ms=3, color=line.get_color())
    stiff = ratios >= 1e2
    guide = error[-1].max() * ratios[-1] / ratios[stiff]
    bottom.loglog(ratios[stiff], guide, 'k--', lw=0.8, label='1 / E_R')
    top.set_ylabel('H about the body origin [kg^0.5 m]\n(dotted: H_inf, two-point model)')
    top.set_title('Fig. 5: one-point model + beam AB -> two-point model')
    top.legend(fontsize=7, loc='best')
    bottom.set_ylabel('|H - H_inf| / |H_inf|')
    bottom.set_xlabel('E_R = G_R (beam AB stiffness / arm stiffness)')
    bottom.axhline(CONVERGED, color='grey', lw=0.8, ls=':')
    bottom.legend(fontsize=8)
    bottom.grid(True, which='both', alpha=0.3)
    fig.tight_layout()
    name = 'fig5.png'
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def run(out: Path, quick: bool = False) -> list[Claim]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data = sweep(QUICK_RATIOS if quick else RATIOS)
    rows = data['rows']
    ratios = [r['E_R'] for r in rows]
    worst = [max(r['error']) for r in rows]
    # where the one-point modes correspond to the two-point ones (every matched MAC > 0.9
    # from there on) the error must fall with E_R; below that it compares different modes
    start = len(rows)
    while start > 0 and min(rows[start - 1]['mac']) > MATCHED:
        start -= 1
    matched = worst[start:]
    decreasing = len(matched) >= 2 and all(b <= a for a, b in zip(matched, matched[1:]))
    last = rows[-1]
    # log-log slope of the worst error over the last two decades
    pick = [i for i, r in enumerate(ratios) if r >= ratios[-1] / 100.0]
    slope = float(np.polyfit(np.log10([ratios[i] for i in pick]),
                             np.log10([worst[i] for i in pick]), 1)[0])
    converged = worst[-1] < CONVERGED and decreasing and min(last['mac']) > 0.999 \
        and len(set(last['match'])) == len(last['match'])
    plot = _plot(out, data)
    fig5 = Claim(
        id='fig5.convergence', figure='Fig. 5',
        paper='H of the one-point model (beam AB, about the body origin, C = E) converges to '
              'H_inf of the two-point model for all vibration modes as E_R and G_R of beam AB '
              'increase.',
        ours=(f'max over {len(last["error"])} modes of |H - H_inf| / |H_inf| = '
              f'{worst[-1]:.1e} at E_R = G_R = {ratios[-1]:.0e} ('
              + ', '.join(f'{w:.1e} at {r:.0e}' for r, w in zip(ratios, worst)
                          if r in (1.0, 1e2, 1e4)) +
              f'); error ~ E_R^{slope:.2f}; MAC of the matched modes >= {min(last["mac"]):.6f}'),
        agrees=bool(converged),
        tolerance=(f'max relative error < {CONVERGED:g} at the largest E_R (every MAC > 0.999 '
                   f'there, one-to-one), non-increasing over the E_R where every matched MAC '
                   f'> {MATCHED:g}'),
        reason='' if converged else 'not converged within the criterion (see values)',
        values={'E_R': ratios, 'worst_error': worst,
                'matched_from_E_R': ratios[start] if start < len(rows) else None,
                'error': [r['error'] for r in rows],
                'mac': [r['mac'] for r in rows], 'match': [r['match'] for r in rows],
                'slope_last_two_decades': slope,
                'frequencies_hz_two_point': data['frequencies_hz'],
                'frequencies_hz_one_point': [r['frequencies_hz'] for r in rows],
                'H_inf': np.asarray(data['H_inf']).tolist()},
        plots=[plot])
    eq17 = origin_independence()
    agrees = eq17['same_frame'] < SAME_FRAME and eq17['turned_frame'] < TURNED_FRAME
    origin = Claim(
        id='eq17.origin', figure='Eq. 17',
        paper='Omega_AR = C H_A + (R x) C P_A does not depend on the origin O_A of the '
              "appendage's coordinates (parallel-axis theorem of modal angular momenta).",
        ours=(f'two-point reflector, {MODES} modes, H_A computed from M and Phi about '
              f'{len(eq17["origins"])} origins O_A ({", ".join(eq17["origins"])}): max '
              f'|Omega_AR - Omega_AR(body origin)| / max|Omega_AR| = {eq17["same_frame"]:.1e}; '
              f'model re-built and re-solved in a turned frame A: {eq17["turned_frame"]:.1e}'),
        agrees=bool(agrees),
        tolerance=(f'< {SAME_FRAME:g} for the same FE solution (round-off), < {TURNED_FRAME:g} '
                   'when re-solved in a turned frame (eigenvector round-off)'),
        reason='' if agrees else 'Omega_AR differs between origins beyond round-off',
        values={'same_frame_max_relative_difference': eq17['same_frame'],
                'turned_frame_max_relative_difference': eq17['turned_frame'],
                'origins': eq17['origins'], 'dcm_BA_turned': eq17['C'],
                'Omega_AR': np.asarray(eq17['Omega_AR']).tolist()})
    return [fig5, origin]
