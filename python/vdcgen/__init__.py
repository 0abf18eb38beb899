"""vdcgen from Python: cylinder forces, dynamics and control of VDC manipulator models.

``Model(path)`` evaluates any model file with the generic evaluator (no compile step);
``generated`` is the model compiled into the package (the generated code), with the same methods.
Errors are ``ModelError`` (a model file that cannot be read) and ``DomainError`` (a state the model
cannot evaluate), both ``ValueError`` subclasses carrying vdcgen's located message.
"""

from __future__ import annotations

import os

import numpy as np

from ._native import DomainError, ModelError, _Controller, _Engine

__all__ = ["Model", "Controller", "ModelError", "DomainError", "generated"]


def _rows(x, width, what):
    """``x`` as a C-contiguous float64 ``(N, width)`` array and whether it was a batch."""
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim == 1:
        return a.reshape(1, -1), False
    if a.ndim != 2:
        raise DomainError(f"{what} has {a.ndim} dimensions, expected 1 (one state) or 2 (N states)")
    return a, True


def _opt(x, what):
    return None if x is None else _rows(x, None, what)[0]


def _vec(x):
    return None if x is None else np.ascontiguousarray(x, dtype=np.float64).ravel()


class Model:
    """One model and one engine: ``Model(path)`` the generic evaluator of a model file."""

    def __init__(self, path: "str | os.PathLike[str]") -> None:
        self._e = _Engine(os.fspath(path))

    @classmethod
    def _compiled(cls) -> "Model":
        m = cls.__new__(cls)
        m._e = _Engine.compiled()
        return m

    @property
    def name(self) -> str:
        return self._e.name

    @property
    def engine(self) -> str:
        return self._e.engine

    @property
    def coordinates(self) -> list:
        return self._e.coordinates

    @property
    def actuators(self) -> list:
        return self._e.actuator_names

    @property
    def home(self) -> np.ndarray:
        return self._e.home

    def reference(self, times):
        """The model's joint reference motion at ``times`` (s): ``(theta, theta_dot, theta_ddot)``,
        each ``(len(times), n)``."""
        return self._e.reference(np.ascontiguousarray(np.ravel(times), dtype=np.float64))

    def forces(self, theta, theta_dot=None, theta_ddot=None, wrench=None) -> np.ndarray:
        """Cylinder forces (N), then drive torques (N·m): ``(actuators,)`` for one state,
        ``(N, actuators)`` for ``(N, n)`` inputs."""
        t, batch = _rows(theta, None, "theta")
        td, tdd, w = _opt(theta_dot, "theta_dot"), _opt(theta_ddot, "theta_ddot"), _opt(wrench, "wrench")
        out = self._e.forces(t, td, tdd, w, batch)
        return out if batch else out[0]

    def forward_dynamics(self, theta, theta_dot=None, actuators=None, wrench=None) -> np.ndarray:
        """θ̈ from θ, θ̇, the actuator outputs and the wrench: ``(n,)`` or ``(N, n)``."""
        t, batch = _rows(theta, None, "theta")
        if actuators is None:
            actuators = np.zeros((t.shape[0], len(self.actuators)))
        a = _rows(actuators, None, "actuators")[0]
        out = self._e.forward_dynamics(t, _opt(theta_dot, "theta_dot"), a, _opt(wrench, "wrench"), batch)
        return out if batch else out[0]

    def evaluate(self, theta, theta_dot=None, theta_ddot=None, wrench=None, *, derivatives=False, regressor=False) -> dict:
        """Everything at one state: the dict ``vdcgen eval --json`` prints."""
        return self._e.evaluate(_vec(theta), _vec(theta_dot), _vec(theta_ddot), _vec(wrench), derivatives, regressor)

    def derivatives(self, theta, theta_dot=None, theta_ddot=None, wrench=None) -> dict:
        """∂a/∂θ, ∂a/∂θ̇, ∂a/∂θ̈, the actuator Jacobian, the mass matrix and the bias (arrays)."""
        return self._e.derivatives(_vec(theta), _vec(theta_dot), _vec(theta_ddot), _vec(wrench))

    def regressor(self, theta, theta_dot=None, theta_ddot=None, wrench=None) -> dict:
        """The identification regressor: ``a = matrix @ parameters + wrench_part``."""
        return self._e.regressor(_vec(theta), _vec(theta_dot), _vec(theta_ddot), _vec(wrench))

    def check(self) -> dict:
        """The model summary of ``vdcgen check`` and its warnings."""
        return self._e.check()

    def controller(self, mode: str = "joint") -> "Controller":
        """The VDC controller of this model (``"joint"`` or ``"cartesian"`` reference)."""
        return Controller(self._e.controller(mode))

    def __repr__(self) -> str:
        return f"vdcgen.Model({self.name!r}, engine={self.engine!r})"


class Controller:
    """A VDC controller: ``step(measurement, reference)`` returns the command."""

    def __init__(self, native: _Controller) -> None:
        self._c = native

    def slots(self, group: str) -> list:
        """``[(name, offset, length)]`` of ``"measurement"``, ``"reference"``, ``"command"``, …"""
        return self._c.slots(group)

    def _flat(self, group, values):
        if isinstance(values, dict):
            flat = np.zeros(self._c.size(group))
            known = {name: (o, n) for name, o, n in self._c.slots(group)}
            for name, v in values.items():
                if name not in known:
                    raise DomainError(f"{group} has no slot `{name}` (it has {', '.join(known)})")
                o, n = known[name]
                flat[o:o + n] = np.ravel(np.asarray(v, dtype=np.float64))
            return flat
        return np.ascontiguousarray(values, dtype=np.float64).ravel()

    def resting_measurement(self, theta) -> np.ndarray:
        return self._c.resting_measurement(_vec(theta))

    def step(self, measurement, reference) -> np.ndarray:
        """One tick. ``measurement``/``reference``: flat arrays or dicts of slot name → values."""
        return self._c.step(self._flat("measurement", measurement), self._flat("reference", reference))

    def state(self) -> np.ndarray:
        return self._c.state()

    def reset(self) -> None:
        self._c.reset()


generated = Model._compiled()
"""The model compiled into the package, evaluated by its generated code."""
