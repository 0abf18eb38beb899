"""vdcgen from Python: cylinder forces, dynamics and control of VDC manipulator models.

``Model(path)`` evaluates any model file with the generic evaluator (no compile step);
``generated`` is the model compiled into the package (the generated code), with the same methods.
Errors are ``ModelError`` (a model file that cannot be read), ``DomainError`` (a state the model
cannot evaluate), ``ShapeError`` (an input of the wrong shape or length) and ``ConfigError`` (a
controller or plant configuration that breaks a rule: a gain, a sample time, a duration or plant
step the machine cannot simulate), all ``ValueError`` subclasses carrying vdcgen's located
message.

The numeric loops (``forces``, ``forward_dynamics`` on a batch, ``simulate``) release the GIL:
other Python threads run meanwhile. A ``Model`` (and a ``Controller``) may be shared by threads:
calls on one object take turns (it holds the engine's buffers behind a lock); for parallel work
give each thread its own ``Model``.
"""

from __future__ import annotations

import os

import numpy as np

from ._native import ConfigError, DomainError, ModelError, ShapeError, _Controller, _Engine

from ._sweep import sweep

__all__ = ["Model", "Controller", "ModelError", "DomainError", "ShapeError", "ConfigError", "generated", "sweep"]


def _rows(x, width, what):
    """``x`` as a C-contiguous float64 ``(N, width)`` array and whether it was a batch."""
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim == 1:
        return a.reshape(1, -1), False
    if a.ndim != 2:
        raise ShapeError(f"{what} has {a.ndim} dimensions, expected 1 (one state) or 2 (N states)")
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

    @property
    def parameter_names(self) -> list:
        """Names of the runtime parameters (``runtime_parameters:`` of the model file, 13 per body:
        ``body.mass``, ``body.com.x`` … ``body.inertia.zz``); empty without them."""
        return self._e.parameter_names

    @property
    def parameters(self) -> np.ndarray:
        """The runtime parameters in force (a copy)."""
        return self._e.parameters

    @property
    def default_parameters(self) -> np.ndarray:
        """The model file's values of the runtime parameters."""
        return self._e.default_parameters

    def set_parameters(self, values=None, **named) -> None:
        """Sets the runtime parameters for every later evaluation: all of them as an array
        (``parameter_names`` order), and/or some by name, as a dict or keywords with the dots as
        ``__`` (``payload__mass=80``). The others keep their values in force."""
        names = self._e.parameter_names
        if values is None or isinstance(values, dict):
            flat = self._e.parameters
            for name, v in {**(values or {}), **{k.replace("__", "."): v for k, v in named.items()}}.items():
                if name not in names:
                    raise DomainError(f"no runtime parameter `{name}` (the model has {', '.join(names) or 'none'})")
                flat[names.index(name)] = float(v)
        else:
            if named:
                raise TypeError("set_parameters: an array of all values, or names, not both")
            flat = np.ascontiguousarray(values, dtype=np.float64).ravel()
        self._e.set_parameters(flat)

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

    def controller(self, mode: str = "joint", config=None, **named) -> "Controller":
        """The VDC controller of this model (``"joint"`` or ``"cartesian"`` reference), configured
        as the model file says, then as ``config``/keywords say (see ``Controller.configure``)."""
        c = Controller(self._e.controller(mode))
        if config or named:
            c.configure(config, **named)
        return c

    def simulate(self, motion="cartesian", duration=None, controller="vdc", adaptation=True, noise=False,
                 uncertainty="published", damping=False, plant_step=None, *, seed=None, smooth=9,
                 states=False) -> dict:
        """The closed loop of ``vdcgen simulate`` with its options and defaults.

        ``motion``: ``"joint"`` (the model's ``reference_motion``), ``"cartesian"`` (its
        ``cartesian_motion``), a CSV file of a joint motion, or ``(times, theta, theta_dot,
        theta_ddot)`` arrays. ``duration`` (s, default the motion's), ``controller`` (``"vdc"``,
        ``"feedforward"``, ``"none"``), ``adaptation``, ``noise`` (published sensor noise,
        ``seed``), ``uncertainty`` (``"published"``, ``"none"``), ``damping`` (``True``: the
        joint damping of ``vdcgen simulate --damping``, the model file's ``joint_damping:``
        section, passive triangle joints included, a ``ValueError`` for a model without one; or
        one value per coordinate, at the coordinates' joints only), ``plant_step`` (s).

        Returns a dict: one numpy array per CSV column (``time_s``, ``theta1_rad`` …, the names
        of ``vdcgen simulate --output``), ``"summary"`` (the ``--json`` object, plus ``ticks``)
        and with ``states=True`` ``"controller_state"`` ``(ticks, len)`` (``Controller.slots(
        "state")`` order). The run uses the model file's parameters (not ``set_parameters``'). A
        run that stops raises ``DomainError`` whose ``partial`` holds the columns so far.
        """
        samples = None
        if isinstance(motion, (tuple, list)):
            t, th, td, tdd = motion
            f = lambda x: np.ascontiguousarray(x, dtype=np.float64)  # noqa: E731
            samples = (f(np.ravel(t)), f(th), f(td), f(tdd))
            motion = "samples"
        else:
            motion = os.fspath(motion)
        if damping is True:
            damping = []
        elif damping is False or damping is None:
            damping = None
        else:
            damping = [float(x) for x in np.ravel(damping)]
            if not damping:
                raise ValueError("damping: one value per coordinate, or True/False")
        return self._e.simulate(motion, samples, smooth, None if duration is None else float(duration), controller,
                                bool(adaptation), bool(noise), uncertainty, damping,
                                None if plant_step is None else float(plant_step), seed, bool(states))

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

    def config(self) -> dict:
        """The configuration in force (``ControllerConfig``): slot name → float or array
        (``slots("config")``: gains, filter coefficients, adaptation rates, bounds, initial
        estimates)."""
        return self._c.config()

    def configure(self, values=None, **named) -> None:
        """Changes slots of the configuration (a dict and/or keywords, name → value: all the
        slot's values, or one for all) and resets the controller to it. Checked first: known
        names, lengths, finite values, positive sample time, 0/1 switches, non-negative gains
        and rates, bounds in order with the initial estimates inside; a ``ConfigError``
        otherwise, and nothing changes."""
        merged = {**(values or {}), **named}
        self._c.configure({k: np.ascontiguousarray(v, dtype=np.float64).ravel() for k, v in merged.items()})


generated = Model._compiled()
"""The model compiled into the package, evaluated by its generated code."""
