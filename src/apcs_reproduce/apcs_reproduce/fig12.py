"""Fig. 12 / Table 3: the ADCS gain change at the boom resonance for the paper's three boom
parameter sets (nominal, worst, test data), on the representative ETS-VI plant.

The computation is the ADCS design's own (``apcs_adcs.design.table3``, documented in
src/apcs_adcs/README.md "Table 3"): the three critical parameters are applied to the plant in
memory; for each drive axis the loop transfer L of the real (discrete) controller on the plant
is evaluated over the nominal boom resonance band, and compared with L0, the same loop with
that boom mode decoupled. Two sizes are reported:

- the resonance itself, max |L - L0|: what a "gain jump at the resonance" of the boom is;
- the loop gain at the resonance, max |L|, which sets the gain margin there.

The paper gives its worst-case and test-data changes but not the ETS-VI loop it computed them
on; the comparison is with our representative plant and our controller.
"""

from __future__ import annotations

from pathlib import Path

from .claim import Claim

PAPER_WORST_DB = 3.6          # paper: worst case 3.6 dB above nominal
PAPER_TEST_DB = -1.1          # paper: test data 1.1 dB below nominal
AGREEMENT_DB = 0.5            # |ours - paper| for "agrees" [dB]


def _rows(plant_path: Path | None = None):
    from apcs_adcs.design import (TABLE3, TABLE3_ONE_AT_A_TIME, default_params, default_plant,
                                  load_plant_data, table3)
    from apcs_adcs.params import load_params_file
    data = load_plant_data(plant_path or default_plant())
    params = load_params_file(default_params())
    # the same with the paddles rigid (their flexible entries removed, their mass stays in J)
    rigid = dict(data)
    rigid['appendages'] = [a for a in data.get('appendages', []) if a.get('kind') != 'paddle']
    return (data, params, table3(data, params, cases=TABLE3[:4]),
            table3(data, params, cases=TABLE3_ONE_AT_A_TIME),
            table3(rigid, params, cases=(TABLE3[0], TABLE3[2])))


def run(out: Path, quick: bool = False, plant_path: Path | None = None) -> list[Claim]:
    """Table 3 claims; writes fig12.png (the analogue of the paper's Fig. 12) into ``out``.
    ``quick`` changes nothing here (the computation takes a few seconds)."""
    from apcs_adcs.design import GAIN_MARGIN_TARGET
    from apcs_adcs.plots import plot_table3

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data, params, rows, single, rigid_rows = _rows(plant_path)
    plot_table3(data, params, out / 'fig12.png')

    def by(case, rows_=rows):
        return {r.axis: r for r in rows_ if r.case == case}

    nominal, worst, test = by('nominal'), by('worst case'), by('test data')
    signed = by("test data, Phi'_AS -0.160")
    rigid_paddles = by('test data', rigid_rows)
    axes = list(nominal)
    values = {
        'axes': axes,
        'nominal': {a: nominal[a]._asdict() for a in axes},
        'worst': {a: worst[a]._asdict() for a in axes},
        'test': {a: test[a]._asdict() for a in axes},
        'test_nominal_sign': {a: signed[a]._asdict() for a in axes},
        'one_at_a_time': [r._asdict() for r in single],
    }
    worst_res = {a: worst[a].resonance_change_db for a in axes}
    worst_loop = {a: worst[a].change_db for a in axes}
    test_res = {a: test[a].resonance_change_db for a in axes}
    fmt = ', '.join
    singles = {r.case: r.resonance_change_db for r in single if r.axis == axes[0]}
    zeta_only = singles.get('worst zeta_ASB only', float('nan'))
    slope_only = singles.get("worst Phi'_AS only", float('nan'))
    disp_only = singles.get('worst Phi_AS only', float('nan'))

    worst_claim = Claim(
        id='table3.worst',
        figure='Fig. 12 / Table 3',
        paper='the gain jump at the boom resonance in the worst case (zeta_ASB 0.007, '
              "Phi'_AS -0.204, Phi_AS 0.078) is 3.6 dB more than in the nominal case",
        ours=('resonance max|L - L0| ' + fmt(f'{a} {v:+.2f} dB' for a, v in worst_res.items())
              + '; loop gain at the resonance max|L| '
              + fmt(f'{a} {v:+.2f} dB' for a, v in worst_loop.items())),
        agrees=all(abs(v - PAPER_WORST_DB) <= AGREEMENT_DB for v in worst_res.values()),
        tolerance=f'resonance change within {AGREEMENT_DB} dB of +3.6 dB on every drive axis',
        reason=(
            'our resonance is excited and sensed through Omega_AS = I_AS Phi\'_AS, so its size '
            "goes as Phi'_AS^2 / zeta_ASB: (0.204/0.157)^2 x 0.01/0.007 = 2.41, +7.6 dB; one "
            f"at a time (axis {axes[0]}): zeta alone {zeta_only:+.2f} dB, Phi'_AS alone "
            f'{slope_only:+.2f} dB, Phi_AS alone {disp_only:+.2f} dB. The paper gives no ETS-VI '
            'loop (controller, K_B, gamma) to say how its loop sees the boom; a loop that sees '
            "it through the RF beam term K_B (gamma Phi_AS + Phi'_AS) would weigh Phi'_AS "
            'once, not twice. The loop gain at the resonance, which sets the margin, changes '
            'far less than either figure.'),
        values=values, plots=['fig12.png'])

    test_claim = Claim(
        id='table3.test_data',
        figure='Fig. 12 / Table 3',
        paper='with the component test data (zeta_ASB 0.013, Phi\'_AS 0.160, Phi_AS 0.060) the '
              'gain jump is 1.1 dB less than in the nominal case',
        ours='resonance max|L - L0| ' + fmt(f'{a} {v:+.2f} dB' for a, v in test_res.items()),
        agrees=all(abs(v - PAPER_TEST_DB) <= AGREEMENT_DB for v in test_res.values()),
        tolerance=f'resonance change within {AGREEMENT_DB} dB of -1.1 dB on every drive axis',
        reason=(
            "with Phi'_AS of the nominal sign (-0.160) the change is the Phi'_AS^2 / zeta_ASB "
            'scaling, (0.160/0.157)^2 x 0.01/0.013 = 0.80, -1.95 dB: '
            + fmt(f'{a} {signed[a].resonance_change_db:+.2f} dB' for a in axes)
            + ". As printed (+0.160) the drive's coupling to the boom mode (Omega_AS = "
            "I_AS Phi'_AS) is reversed against the mode's tip translation and its coupling to "
            'the body, and the change then depends on what else moves with the boom mode: '
            "apm_az's (rocking about y) barely couples to the rest and gives the paper's "
            "figure; apm_el's (rocking about x, roll) mixes with the paddles' out-of-plane "
            'bending modes, which move its change. With the paddles rigid: '
            + fmt(f'{a} {rigid_paddles[a].resonance_change_db:+.2f} dB' for a in axes)
            + '. The paper gives no ETS-VI loop to compare the coupling with.'),
        values={'test': values['test'], 'test_nominal_sign': values['test_nominal_sign'],
                'test_rigid_paddles': {a: rigid_paddles[a]._asdict() for a in axes}},
        plots=['fig12.png'])

    margins = {a: worst[a].margin_db for a in axes}
    margin_claim = Claim(
        id='table3.margin',
        figure='Fig. 12 / Table 3',
        paper='both gain changes are compensated by (within) the gain margin of the control '
              'system',
        ours=('gain margin at the boom resonance, worst case: '
              + fmt(f'{a} {m:.1f} dB' for a, m in margins.items())
              + '; test data: ' + fmt(f'{a} {test[a].margin_db:.1f} dB' for a in axes)),
        agrees=all(m >= GAIN_MARGIN_TARGET for m in margins.values())
        and all(test[a].margin_db >= GAIN_MARGIN_TARGET for a in axes),
        tolerance=f'margin at the boom resonance >= {GAIN_MARGIN_TARGET:g} dB (the ADCS '
                  'requirement) in every case and axis',
        values={'margin_db': {'worst': margins,
                              'test': {a: test[a].margin_db for a in axes},
                              'nominal': {a: nominal[a].margin_db for a in axes}}},
        plots=['fig12.png'])
    return [worst_claim, test_claim, margin_claim]
