"""Type stubs of the vdcgen Python package."""

import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

class ModelError(ValueError):
    """A model file that cannot be read; the message lists every error, located (file:line:col)."""

class DomainError(ValueError):
    """A state or input the model cannot evaluate (NaN, a coordinate outside its range, a stroke
    outside its cylinder, …).

    Raised by ``Model.simulate`` when the run stops: ``partial`` then holds the columns so far."""

    partial: Dict[str, Array]

class ShapeError(ValueError):
    """An input of the wrong shape or length (a batch with the wrong number of columns, …)."""

class ConfigError(ValueError):
    """A controller or plant configuration that breaks a rule (unknown slot, wrong length,
    negative gain, a sample time not positive, bounds out of order, an initial estimate outside
    its bounds, a plant step that does not divide the sample time, a duration beyond what can be
    simulated, …)."""

ConfigValue = Union[float, ArrayLike]

class Controller:
    def slots(self, group: str) -> List[Tuple[str, int, int]]: ...
    def resting_measurement(self, theta: ArrayLike) -> Array: ...
    def step(
        self,
        measurement: Union[ArrayLike, Dict[str, ArrayLike]],
        reference: Union[ArrayLike, Dict[str, ArrayLike]],
    ) -> Array: ...
    def state(self) -> Array: ...
    def reset(self) -> None: ...
    def config(self) -> Dict[str, Union[float, Array]]: ...
    def configure(self, values: Optional[Dict[str, ConfigValue]] = None, **named: ConfigValue) -> None: ...

class Model:
    def __init__(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def engine(self) -> str: ...
    @property
    def coordinates(self) -> List[str]: ...
    @property
    def actuators(self) -> List[str]: ...
    @property
    def home(self) -> Array: ...
    @property
    def parameter_names(self) -> List[str]: ...
    @property
    def parameters(self) -> Array: ...
    @property
    def default_parameters(self) -> Array: ...
    def set_parameters(self, values: Union[ArrayLike, Dict[str, float], None] = None, **named: float) -> None: ...
    def reference(self, times: ArrayLike) -> Tuple[Array, Array, Array]: ...
    def forces(
        self,
        theta: ArrayLike,
        theta_dot: Optional[ArrayLike] = None,
        theta_ddot: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
    ) -> Array: ...
    def forward_dynamics(
        self,
        theta: ArrayLike,
        theta_dot: Optional[ArrayLike] = None,
        actuators: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
    ) -> Array: ...
    def evaluate(
        self,
        theta: ArrayLike,
        theta_dot: Optional[ArrayLike] = None,
        theta_ddot: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
        *,
        derivatives: bool = False,
        regressor: bool = False,
    ) -> Dict[str, Any]: ...
    def derivatives(
        self,
        theta: ArrayLike,
        theta_dot: Optional[ArrayLike] = None,
        theta_ddot: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
    ) -> Dict[str, Array]: ...
    def regressor(
        self,
        theta: ArrayLike,
        theta_dot: Optional[ArrayLike] = None,
        theta_ddot: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
    ) -> Dict[str, Array]: ...
    def check(self) -> Dict[str, Any]: ...
    def controller(
        self, mode: str = "joint", config: Optional[Dict[str, ConfigValue]] = None, **named: ConfigValue
    ) -> Controller: ...
    def simulate(
        self,
        motion: Union[str, "os.PathLike[str]", Tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike]] = "cartesian",
        duration: Optional[float] = None,
        controller: str = "vdc",
        adaptation: bool = True,
        noise: bool = False,
        uncertainty: str = "published",
        damping: Union[bool, ArrayLike] = False,
        plant_step: Optional[float] = None,
        *,
        seed: Optional[int] = None,
        smooth: int = 9,
        states: bool = False,
    ) -> Dict[str, Any]: ...

generated: Model

def sweep(
    model: Union[str, "os.PathLike[str]"],
    sweep: Union[str, "os.PathLike[str]", Dict[str, Any]],
    *,
    jobs: Optional[int] = None,
    client: Optional[Any] = None,
) -> List[Dict[str, Any]]: ...
