"""A plant: its parameters, assembled equations, linear and nonlinear models, in one object."""

from __future__ import annotations

from functools import cached_property
from pathlib import Path

from apcs_common.resources import locate

from .assembly import Assembly, assemble
from .linear import StateSpace, ZohIntegrator, state_space
from .nonlinear import NonlinearModel
from .params import PlantParams, parse_plant
from .quantities import load_yaml


class Plant:
    """Entry point to the dynamics core.

    >>> plant = Plant.from_file('ros2_ws/config/plants/apparatus1.yaml')
    >>> zoh = plant.zoh()               # exact ZOH of the linear model
    >>> x = zoh.step(zoh.initial_state(), u, 1e-3)
    """

    def __init__(self, params: PlantParams):
        self.params = params

    @classmethod
    def from_file(cls, path: str | Path) -> Plant:
        """Load and validate a plant file, assembling it once (as load_plant does, which
        rejects a mass matrix that is not positive definite)."""
        path = locate(path)             # a path, or package://<pkg>/<path>
        plant = cls(parse_plant(load_yaml(path), path))
        plant.assembly  # noqa: B018 -- validates, and is kept
        return plant

    @cached_property
    def assembly(self) -> Assembly:
        return assemble(self.params)

    @cached_property
    def linear(self) -> StateSpace:
        return state_space(self.assembly)

    def zoh(self) -> ZohIntegrator:
        return ZohIntegrator(self.linear)

    def nonlinear(self) -> NonlinearModel:
        return NonlinearModel(self.assembly)


def load_plant(path: str | Path) -> PlantParams:
    """Read and validate a plant file, assembled once (which rejects a mass matrix that is not
    positive definite).

    Raises:
        ParameterError: naming the file, the key, the value and what was expected.
    """
    return Plant.from_file(path).params
