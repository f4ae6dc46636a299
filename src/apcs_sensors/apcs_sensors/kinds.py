"""The four sensor kinds of the ETS-VI pointing system and their default configurations.

The defaults are representative of the late-1980s hardware of ETS-VI's class, not flight data:
every number carries its reasoning. Angles in rad, rates in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ParameterError
from .params import SensorParams

DEG = math.pi / 180.0
ADC_BITS = 16
"""Converter resolution assumed for the earth sensor, the gyro and the RF sensor: a 16-bit
converter over the full range [-range, +range], quantisation 2 range / 2^16, well below the
noise of each."""


def _adc_step(full_range: float) -> float:
    return 2.0 * full_range / 2 ** ADC_BITS


@dataclass(frozen=True)
class SensorKind:
    """A kind of sensor: its name (the parameter prefix), its axes and their unit, and its
    default configuration."""

    name: str
    title: str
    axes: tuple[str, ...]
    unit: str
    defaults: SensorParams

    @property
    def size(self) -> int:
        return len(self.axes)


EARTH_RANGE = 10.0 * DEG   # IR earth sensors of the era: linear over about +-10 deg (fine mode)
GYRO_RANGE = 2.0 * DEG     # rate gyro package, fine range +-2 deg/s, far above pointing rates
RF_RANGE = 0.1 * DEG       # monopulse RF sensor: linear over about +-0.1 deg, then saturates
APM_RANGE = math.pi        # APM angle sensor: absolute encoder; no limit inside the drive's range

EARTH = SensorKind(
    name='earth', title='earth sensor', axes=('roll', 'pitch', 'yaw'), unit='rad',
    defaults=SensorParams(
        name='earth', size=3,
        period=0.1,                 # 10 Hz output, as ACS attitude sensors of the era
        latency=0.1,                # one sample of processing delay (scan and filtering)
        noise=0.02 * DEG,           # 0.02 deg (1 sigma), within the era's 0.01-0.03 deg
        quantization=_adc_step(EARTH_RANGE),
        range=EARTH_RANGE,
        seed=1))

GYRO = SensorKind(
    name='gyro', title='gyro', axes=('x', 'y', 'z'), unit='rad/s',
    defaults=SensorParams(
        name='gyro', size=3,
        period=0.01,                # 100 Hz
        noise=1.0e-5,               # 1e-5 rad/s (1 sigma) per sample, rate gyros of the era
        quantization=_adc_step(GYRO_RANGE),
        range=GYRO_RANGE,
        seed=2))

RF = SensorKind(
    name='rf', title='RF sensor', axes=('x', 'y'), unit='rad',
    defaults=SensorParams(
        name='rf', size=2,
        period=0.01,                # 100 Hz, the ADCS rate
        noise=1.0e-4 * DEG,         # 1e-4 deg (1 sigma): fine pointing sensor
        quantization=_adc_step(RF_RANGE),
        range=RF_RANGE,
        seed=3))

APM = SensorKind(
    name='apm', title='APM angle sensor', axes=('apm_az', 'apm_el'), unit='rad',
    defaults=SensorParams(
        name='apm', size=2,
        period=0.01,                # 100 Hz, the ADCS rate
        noise=0.0,                  # an encoder: quantisation only
        quantization=2.0 * math.pi / 2 ** 19,   # 19-bit absolute encoder: 1.2e-5 rad
        range=APM_RANGE,
        seed=4))

KINDS: dict[str, SensorKind] = {kind.name: kind for kind in (EARTH, GYRO, RF, APM)}
DEFAULT_SENSORS = tuple(KINDS)

MIRROR = SensorKind(
    name='mirror', title='mirror drive angle sensor (apparatus 2)', axes=('mirror',), unit='rad',
    defaults=SensorParams(
        name='mirror', size=1,
        period=0.01,                # 100 Hz, the rate of the apparatus-2 mirror controller
        noise=0.0,                  # the paper gives no data on the dc motor's angle sensor:
        quantization=0.0,           # ideal by default (a system file may set its own)
        range=APM_RANGE,
        seed=5))
"""The drive angle of apparatus 2's mirror (plants/apparatus2.yaml, one drive axis named
``mirror``): reads joint ``mirror`` of ``truth/apm``, publishes it on ``sensors/apm``. Not an
ETS-VI sensor, so not in :data:`KINDS` nor hosted by default; ``sensors:=[mirror]`` hosts it."""

EXTRA_KINDS: dict[str, SensorKind] = {MIRROR.name: MIRROR}
"""Kinds for the laboratory apparatus, hosted only when named."""


def kind_named(name: str) -> SensorKind:
    """The kind called ``name``.

    Raises:
        ParameterError: no such kind (names the known kinds).
    """
    try:
        return {**KINDS, **EXTRA_KINDS}[name]
    except (KeyError, TypeError):
        raise ParameterError(f'sensors: unknown sensor {name!r} (expected some of '
                             f'{list(KINDS) + list(EXTRA_KINDS)})') from None
