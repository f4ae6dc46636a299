"""The DDS environment of every apcs process (loopback only by default).

Call :func:`ensure_dds_environment` before ``rclpy.init``. It keeps whatever the user set and
fills in the rest:

- ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp``;
- ``FASTRTPS_DEFAULT_PROFILES_FILE`` and ``FASTDDS_DEFAULT_PROFILES_FILE``: the profile named by
  ``APCS_DDS_PROFILE`` (a path), else the shipped loopback-only profile. Fast DDS 2.14 (the
  Jazzy wheels) reads only the FASTRTPS_ name; 3.x reads the FASTDDS_ one;
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless a non-loopback profile was chosen;
- ``ROS_DOMAIN_ID``: kept if set, else ``DEFAULT_DOMAIN_ID``.

What it keeps is checked first (``ConfigurationError``, before any DDS participant exists): a
``RMW_IMPLEMENTATION`` other than ``rmw_fastrtps_cpp`` (the profile is a Fast DDS one: another
RMW would ignore it, and the loopback-only rule with it; one not installed made the node
exit with rcl's status 102), and a ``ROS_DOMAIN_ID`` that is not an integer 0-232 (Fast DDS
printed "Calculated port number is too high" and the node exited 1).
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ElementTree
from collections.abc import MutableMapping
from importlib import resources
from pathlib import Path

from .errors import ConfigurationError
from .lease import DOMAIN_IDS

DEFAULT_DOMAIN_ID = 42
XMLPARSER_ERROR = re.compile(r'XMLPARSER(\x1b\[[0-9;]*m|\s)*Error')


def loopback_profile() -> Path:
    """Path of the shipped loopback-only Fast DDS profile."""
    return Path(str(resources.files('apcs_common') / 'dds' / 'fastdds_loopback.xml'))


def check_profile(path: Path) -> None:
    """Raise ConfigurationError unless ``path`` is a readable, well-formed XML profile.

    Fast DDS silently ignores a profile it cannot parse and falls back to multicast on every
    interface; checking the XML first turns that into an error."""
    try:
        ElementTree.parse(path)
    except FileNotFoundError:
        raise ConfigurationError(f'{path}: Fast DDS profile not found') from None
    except ElementTree.ParseError as exc:
        raise ConfigurationError(f'{path}: Fast DDS profile is not well-formed XML: {exc}') from None


def check_rmw(env: MutableMapping[str, str] | None = None) -> None:
    """Raise ConfigurationError if ``RMW_IMPLEMENTATION`` (in ``env``, default ``os.environ``)
    names another RMW than rmw_fastrtps_cpp. Also called before a node's module is imported
    (``cliargs.Command``): rcl checks the variable when its library loads, at ``import
    rclpy``, and exits the process with status 102 if the RMW is not there."""
    env = os.environ if env is None else env
    rmw = env.get('RMW_IMPLEMENTATION')
    if rmw and rmw != 'rmw_fastrtps_cpp':
        raise ConfigurationError(f'RMW_IMPLEMENTATION={rmw!r}: expected rmw_fastrtps_cpp, the '
                                 'RMW apcs runs on (its DDS profile, loopback-only by default, '
                                 'is a Fast DDS profile); unset it')


def ensure_dds_environment(env: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """Fill in the apcs DDS environment in ``env`` (default ``os.environ``); return what it set."""
    env = os.environ if env is None else env
    chosen: dict[str, str] = {}
    check_rmw(env)
    domain = env.get('ROS_DOMAIN_ID')
    # rcl reads it with strtoul(base 0) and refuses text left over: a plain decimal only
    if domain and not (re.fullmatch(r'0|[1-9][0-9]*', domain) and int(domain) in DOMAIN_IDS):
        raise ConfigurationError(f'ROS_DOMAIN_ID={domain!r}: expected an integer '
                                 f'{DOMAIN_IDS[0]}-{DOMAIN_IDS[-1]}')
    profile = env.get('APCS_DDS_PROFILE') or env.get('FASTRTPS_DEFAULT_PROFILES_FILE') \
        or env.get('FASTDDS_DEFAULT_PROFILES_FILE') or str(loopback_profile())
    check_profile(Path(profile))
    defaults = {
        'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp',
        'FASTRTPS_DEFAULT_PROFILES_FILE': profile,
        'FASTDDS_DEFAULT_PROFILES_FILE': profile,
        'ROS_DOMAIN_ID': str(DEFAULT_DOMAIN_ID),
    }
    if Path(profile).resolve() == loopback_profile().resolve():
        defaults['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    if env.get('APCS_DDS_PROFILE'):
        # an explicit choice wins over inherited profile variables
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = env['FASTDDS_DEFAULT_PROFILES_FILE'] = profile
    for key, value in defaults.items():
        if not env.get(key):
            env[key] = value
            chosen[key] = value
    return chosen


def is_xmlparser_error(line: str) -> bool:
    """True for Fast DDS's 'XMLPARSER Error' line (printed on stdout, with colour codes)."""
    return bool(XMLPARSER_ERROR.search(line))
