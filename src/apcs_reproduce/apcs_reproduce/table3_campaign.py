"""Table 3 as a campaign: the spread of the ADCS gain change at the boom resonance when the
boom's critical parameters are uncertain (ros2_ws/config/campaigns/table3.yaml, run by
``apcs_campaign``): 1,000 plants with zeta_ASB, Phi'_AS and Phi_AS uniform within +-30 % of
nominal on a Latin hypercube (``quick``: the first 200 of another hypercube of 200, in this
process), against the paper's +3.6 dB worst case and -1.1 dB test data and the design's 6 dB
margin at the boom resonance.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

from .claim import Claim

CAMPAIGN = 'config/campaigns/table3.yaml'    # of apcs_bringup
PAPER_WORST_DB = 3.6
PAPER_TEST_DB = -1.1


def campaign_file() -> Path:
    from apcs_common.resources import share_directory
    return share_directory('apcs_bringup') / CAMPAIGN


def run(out: Path, quick: bool = False, samples: int | None = None) -> list[Claim]:
    from apcs_campaign import execute, report
    from apcs_campaign.run import prepare
    from apcs_campaign.spec import load_campaign
    campaign = load_campaign(campaign_file())
    if quick or samples:
        campaign = dataclasses.replace(campaign, samples=samples or 200)
    folder = Path(out) / 'table3_campaign'
    shutil.rmtree(folder, ignore_errors=True)
    prepared = prepare(campaign)
    rows = execute.execute(prepared, folder, workers=0 if quick else None, progress=False)
    summary = report.write(prepared, rows, folder)
    change = summary['metrics']['adcs_gain_change_db']
    margin = summary['metrics']['boom_margin_db']
    meets = margin['meets_budget']
    low, high = meets['interval']
    ours = (f'{summary["runs"]} plants, zeta_ASB, Phi\'_AS, Phi_AS each +-30 %: loop gain '
            f'change at the boom resonance P50 {change["P50"]:+.2f} dB, P95 {change["P95"]:+.2f}'
            f' dB, largest {change["max"]:+.2f} dB, smallest {change["min"]:+.2f} dB; '
            f'{meets["probability"] * 100:.1f} % of the plants keep the 6 dB margin '
            f'(95 % CI {low * 100:.1f}-{high * 100:.1f} %), smallest margin '
            f'{margin["min"]:.1f} dB')
    return [Claim(
        id='table3.campaign', figure='Table 3 (campaign)',
        paper=f'the critical boom parameters off nominal change the ADCS gain at the boom '
              f'resonance by at most {PAPER_WORST_DB:+.1f} dB (worst case), '
              f'{PAPER_TEST_DB:+.1f} dB for the test data; the loop keeps its margin',
        ours=ours, agrees=meets['runs'] == meets['of'],
        tolerance='every sampled plant keeps the design\'s 6 dB margin at the boom resonance',
        reason=(f'the spread of the loop gain at the resonance ({change["min"]:+.2f} to '
                f'{change["max"]:+.2f} dB) is far narrower than the paper\'s worst case: as in '
                'the Table 3 rows above, in this plant the loop gain at the resonance moves '
                'much less than the resonance itself'),
        values={'runs': summary['runs'], 'change_db': {k: change[k] for k in
                                                       ('P50', 'P95', 'P99.73', 'min', 'max')},
                'margin_db': {k: margin[k] for k in ('P50', 'P95', 'min', 'max')},
                'within_margin': meets},
        plots=[f'table3_campaign/{name}' for name in summary['plots']])]
