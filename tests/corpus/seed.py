"""A few cases from issue 15's list, to try the harness (to be spread over the kind modules)."""
from badinput import case

CASES = [
    case('cli/linear-plant-is-a-directory', 'apcs-linear', lambda f: [str(f)], 'directory'),
    case('cli/launch-domain-id-300', 'apcs-launch', ['ets6', '--domain-id', '300', '--duration', '1'], '300'),
    case('cli/launch-domain-id-minus-1', 'apcs-launch', ['ets6', '--domain-id', '-1', '--duration', '1'], '-1'),
    case('cli/launch-only-comma', 'apcs-launch', ['ets6', '--only', ',', '--duration', '1'], '--only'),
    case('cli/launch-duration-1e300', 'apcs-launch', ['ets6', '--duration', '1e300'], '1e300'),
    case('cli/launch-set-step-abc', 'apcs-launch', ['ets6', '--set', 'dynamics.step=abc', '--duration', '1'], 'abc'),
    case('cli/launch-set-stepp', 'apcs-launch', ['ets6', '--set', 'dynamics.stepp=0.01', '--duration', '1'], 'stepp'),
]
