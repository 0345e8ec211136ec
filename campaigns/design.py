"""The fixed design a campaign flies, and the quantities a dispersion file may disperse.

The design is what the engineer chose and does not know to vary: the
controller (designed once, on the nominal satellite), the sensor, the
thrusters, the evaluation's settings.  A dispersion file's ``[design]``
table overrides its defaults; its ``[disperse]`` tables make some of the
same quantities, and the satellite's parameters, random.

Quantities (units: the satellite's unit system for every satellite
parameter, force, moment and torque; SI for angles and time):

- paper schema (`statespace.Satellite`): ``satellite.body_mass``,
  ``satellite.body_inertia``, ``satellite.body_radius``, ``satellite.boom_length``,
  ``satellite.boom_mass_per_length``, ``satellite.boom_bending_stiffness``,
  ``satellite.tip_mass``;
- general schema (`statespace.GeneralSatellite`): ``satellite.body.mass``,
  ``satellite.body.inertia`` (a factor on the nominal tensor), and per boom
  ``satellite.boom.<name>.<field>`` with field ``length``,
  ``mass_per_length``, ``bending_stiffness`` (a factor on both planes),
  ``torsional_stiffness``, ``tip_mass``; ``<name>`` = ``"*"`` disperses that
  field of every boom, each boom drawn on its own;
- ``zeta``: the damping ratio of every flexible mode;
- the `Design` fields: ``controller.bandwidth_rad_s``, ``controller.damping``,
  ``controller.derivative_filter``, ``controller.inertia``,
  ``sensor.noise_rad``, ``sensor.bias_rad``, ``thruster.max_torque``,
  ``thruster.misalignment_rad``, ``disturbance.peak_force``.
"""

__all__ = ["Design", "DESIGN_QUANTITIES", "SatelliteQuantities", "quantity_unit"]

import math
import numbers
from dataclasses import dataclass, fields, replace

import numpy as np

from statespace import GeneralSatellite, Satellite
from statespace.limits import MAX_MODES
from statespace.units import unit_system

#: Frisch's microthruster: a 1 micro-pound peak (lb); converted into each satellite's force unit
PAPER_PEAK_FORCE_LB = 1e-6


#: the Design fields that take one of a few words
_CHOICES = {"axis": ("x", "y", "z", "all"), "buckling_stations": ("root", "boom")}


@dataclass(frozen=True)
class Design:
    """The fixed settings of a campaign (the ``[design]`` table of a dispersion file).

    Attributes
    ----------
    modes : int
        Flexible modes in each sample's plant (margins, closed loop).
    zeta : float
        Modal damping ratio of every flexible mode, [0, 1) (dispersible as ``zeta``).
    controller_bandwidth_rad_s : float
        Rigid-body bandwidth of the PD attitude controller, rad/s.
    controller_damping : float
        Its damping ratio.
    controller_derivative_filter : float
        Derivative filter pole, in multiples of the bandwidth.
    controller_inertia : float or None
        The inertia the controller was designed for (satellite units); default
        the nominal satellite's (the design does not know a sample's inertia).
    axis : str
        General satellites: ``"x"``, ``"y"``, ``"z"`` or ``"all"`` (every axis, the worst reported).
    dt_s : float or None
        Margins: None for the continuous loop, else the sample time (s) of a
        zero-order-hold controller (Tustin-discretized PD), analysed exactly.
    delay_steps : int
        Margins of the sampled loop: computation delay, in samples.
    steps : int
        Closed loop: fixed steps of `dt_closed_loop_s` per run.
    dt_closed_loop_s : float
        Closed loop: controller and plant step, s.
    slew_rad : float
        Closed loop: the attitude command (0: a hold).
    max_torque : float
        Closed loop: torque of the control thruster pair (satellite units).
    min_on_time_s : float
        Closed loop: minimum on-time of a firing, s.
    misalignment_rad : float
        Closed loop: tilt of both thrusters of the pair; the couple keeps no
        net force and delivers cos(tilt) of its torque.
    pwpf_gain, pwpf_time_constant_s, pwpf_on_threshold, pwpf_hysteresis : float
        The pulse-width pulse-frequency modulator.
    sensor_noise_rad, sensor_bias_rad : float
        Attitude sensor noise (standard deviation) and bias, rad.
    peak_force : float or None
        Peak of the triangular microthruster force at the root of boom 1
        (satellite force unit); default Frisch's 1 micro-pound in the
        satellite's unit.
    buckling_moment : float or None
        Buckling: the critical bending moment (satellite moment unit); required
        by the buckling evaluation.
    buckling_stations : {"root", "boom"}
        Buckling: where the moment is taken: the booms' roots, or anywhere
        along them (slower).
    resonances : int
        Buckling: the first modes driven at resonance, each in turn.
    model_modes : int
        Buckling: modes summed in each response (>= resonances).
    rise_fraction : float
        Buckling: t1/t2 of the triangular wave.
    harmonics : int
        Buckling: Fourier harmonics of the wave.
    isp_s : float
        Closed loop: specific impulse for the propellant mass, s.
    """

    modes: int = 20
    zeta: float = 1e-3
    controller_bandwidth_rad_s: float = 0.003
    controller_damping: float = 0.7
    controller_derivative_filter: float = 10.0
    controller_inertia: float = None
    axis: str = "all"
    dt_s: float = None
    delay_steps: int = 0
    steps: int = 20_000
    dt_closed_loop_s: float = 0.1
    slew_rad: float = 5e-3
    max_torque: float = 1e-4
    min_on_time_s: float = 0.05
    misalignment_rad: float = 0.0
    pwpf_gain: float = 4.5
    pwpf_time_constant_s: float = 1.0
    pwpf_on_threshold: float = 0.45
    pwpf_hysteresis: float = 0.36
    sensor_noise_rad: float = 1e-6
    sensor_bias_rad: float = 0.0
    peak_force: float = None
    buckling_moment: float = None
    buckling_stations: str = "root"
    resonances: int = 10
    model_modes: int = 40
    rise_fraction: float = 1 / 3
    harmonics: int = 60
    isp_s: float = 70.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _CHOICES:
                if value not in _CHOICES[f.name]:
                    raise ValueError(f"design.{f.name} must be one of {', '.join(_CHOICES[f.name])}, got {value!r}")
                continue
            if value is None and f.default is None:
                continue
            integer = isinstance(f.default, int) and not isinstance(f.default, bool)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                    or (integer and not isinstance(value, numbers.Integral)) or not math.isfinite(value):
                kind = "an integer" if integer else "a finite number"
                raise ValueError(f"design.{f.name} must be {kind}, got {value!r}")
        checks = (
            ("modes", 1 <= self.modes <= MAX_MODES, f"in [1, {MAX_MODES}]"),
            ("zeta", 0 <= self.zeta < 1, "in [0, 1)"),
            ("controller_bandwidth_rad_s", self.controller_bandwidth_rad_s > 0, "> 0 rad/s"),
            ("controller_damping", self.controller_damping > 0, "> 0"),
            ("controller_derivative_filter", self.controller_derivative_filter > 0, "> 0"),
            ("controller_inertia", self.controller_inertia is None or self.controller_inertia > 0, "> 0"),
            ("dt_s", self.dt_s is None or self.dt_s > 0, "> 0 s"),
            ("delay_steps", 0 <= self.delay_steps <= 100, "in [0, 100]"),
            ("steps", 1 <= self.steps <= 10_000_000, "in [1, 10000000]"),
            ("dt_closed_loop_s", self.dt_closed_loop_s > 0, "> 0 s"),
            ("slew_rad", abs(self.slew_rad) <= math.pi, "in [-pi, pi] rad"),
            ("max_torque", self.max_torque > 0, "> 0"),
            ("min_on_time_s", 0 <= self.min_on_time_s <= self.dt_closed_loop_s, "in [0, dt_closed_loop_s]"),
            ("misalignment_rad", abs(self.misalignment_rad) < math.pi / 2, "in (-pi/2, pi/2) rad"),
            ("pwpf_gain", self.pwpf_gain > 0, "> 0"),
            ("pwpf_time_constant_s", self.pwpf_time_constant_s > 0, "> 0 s"),
            ("pwpf_on_threshold", self.pwpf_on_threshold > 0, "> 0"),
            ("pwpf_hysteresis", 0 <= self.pwpf_hysteresis < self.pwpf_on_threshold, "in [0, pwpf_on_threshold)"),
            ("sensor_noise_rad", self.sensor_noise_rad >= 0, ">= 0 rad"),
            ("peak_force", self.peak_force is None or self.peak_force > 0, "> 0"),
            ("buckling_moment", self.buckling_moment is None or self.buckling_moment > 0, "> 0"),
            ("resonances", 1 <= self.resonances <= 1000, "in [1, 1000]"),
            ("model_modes", self.resonances <= self.model_modes <= MAX_MODES, f"in [resonances, {MAX_MODES}]"),
            ("rise_fraction", 0 < self.rise_fraction < 1, "in (0, 1)"),
            ("harmonics", 1 <= self.harmonics <= 10_000, "in [1, 10000]"),
            ("isp_s", self.isp_s > 0, "> 0 s"),
        )
        for name, ok, accepted in checks:
            if not ok:
                raise ValueError(f"design.{name} must be {accepted}, got {getattr(self, name)!r}")

    @classmethod
    def from_table(cls, table):
        """A `Design` from the ``[design]`` table (a dict); unknown keys are refused by name."""
        if not isinstance(table, dict):
            raise ValueError(f"[design] must be a table, got {table!r}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(table) - names)
        if unknown:
            raise ValueError(f"[design]: unknown keys {unknown}; accepted: {sorted(names)}")
        return cls(**table)

    def controller_inertia_for(self, satellite):
        """The rigid inertia the controller is designed on: `controller_inertia`, else the paper
        satellite's total inertia (a general satellite's is per axis: NaN here)."""
        if self.controller_inertia is not None:
            return float(self.controller_inertia)
        return float(satellite.total_inertia) if isinstance(satellite, Satellite) else math.nan

    def peak_force_for(self, satellite):
        """The microthruster's peak force in the satellite's force unit."""
        if self.peak_force is not None:
            return self.peak_force
        units = unit_system(satellite.units)
        return PAPER_PEAK_FORCE_LB * unit_system("US").n_per_force / units.n_per_force


#: dispersible design quantity -> the Design field it sets
DESIGN_QUANTITIES = {
    "zeta": "zeta",
    "controller.bandwidth_rad_s": "controller_bandwidth_rad_s",
    "controller.damping": "controller_damping",
    "controller.derivative_filter": "controller_derivative_filter",
    "controller.inertia": "controller_inertia",
    "sensor.noise_rad": "sensor_noise_rad",
    "sensor.bias_rad": "sensor_bias_rad",
    "thruster.max_torque": "max_torque",
    "thruster.misalignment_rad": "misalignment_rad",
    "disturbance.peak_force": "peak_force",
}

_PAPER_FIELDS = ("body_mass", "body_inertia", "body_radius", "boom_length", "boom_mass_per_length",
                 "boom_bending_stiffness", "tip_mass")
_BOOM_FIELDS = ("length", "mass_per_length", "bending_stiffness", "torsional_stiffness", "tip_mass")
#: quantities dispersed as a factor on a nominal tensor or pair
_FACTOR_QUANTITIES = ("body.inertia", "bending_stiffness")


#: the unit of each design quantity: a UnitSystem attribute of the satellite's units, or a fixed SI unit
_DESIGN_UNITS = {"zeta": "", "controller.bandwidth_rad_s": "rad/s", "controller.damping": "",
                 "controller.derivative_filter": "x bandwidth", "controller.inertia": "@inertia",
                 "sensor.noise_rad": "rad", "sensor.bias_rad": "rad", "thruster.max_torque": "@moment",
                 "thruster.misalignment_rad": "rad", "disturbance.peak_force": "@force"}
_FIELD_UNITS = {"body_mass": "mass", "body_inertia": "inertia", "body_radius": "length", "boom_length": "length",
                "boom_mass_per_length": "mass_per_length", "boom_bending_stiffness": "bending_stiffness",
                "tip_mass": "mass", "mass": "mass", "length": "length", "mass_per_length": "mass_per_length",
                "torsional_stiffness": "bending_stiffness"}


def quantity_unit(satellite, quantity):
    """The unit of `quantity` for `satellite` as text ("" for a ratio or a factor), for labels."""
    units = unit_system(satellite.units)
    if quantity in _DESIGN_UNITS:
        unit = _DESIGN_UNITS[quantity]
        return getattr(units, unit[1:]) if unit.startswith("@") else unit
    field = quantity.rsplit(".", 1)[-1]
    if isinstance(satellite, GeneralSatellite) and quantity.split(".", 1)[1].endswith(_FACTOR_QUANTITIES):
        return "x nominal"
    return getattr(units, _FIELD_UNITS[field], "") if field in _FIELD_UNITS else ""


class SatelliteQuantities:
    """The dispersible parameters of one nominal satellite, and the satellite of a sample.

    Parameters
    ----------
    satellite : Satellite or GeneralSatellite
        The nominal satellite.
    """

    def __init__(self, satellite):
        if not isinstance(satellite, (Satellite, GeneralSatellite)):
            raise ValueError(f"satellite must be a statespace.Satellite or GeneralSatellite, got "
                             f"{type(satellite).__name__}")
        self.satellite = satellite
        self.general = isinstance(satellite, GeneralSatellite)
        if self.general:
            self.boom_names = [boom.name for boom in satellite.booms]
            self.names = (["satellite.body.mass", "satellite.body.inertia"]
                          + [f"satellite.boom.{b}.{f}" for b in self.boom_names for f in _BOOM_FIELDS])
        else:
            self.names = [f"satellite.{f}" for f in _PAPER_FIELDS]

    def expand(self, quantity):
        """The quantities a dispersion of `quantity` stands for (``boom.*`` is one per boom)."""
        if self.general and quantity.startswith("satellite.boom.*."):
            field = quantity[len("satellite.boom.*."):]
            return [f"satellite.boom.{b}.{field}" for b in self.boom_names]
        return [quantity]

    def _boom_field(self, quantity):
        """(boom index, field) of ``satellite.boom.<name>.<field>`` (a boom name may hold dots)."""
        name, field = quantity[len("satellite.boom."):].rsplit(".", 1)
        return self.boom_names.index(name), field

    def check(self, quantity):
        if quantity not in self.names:
            schema = "general" if self.general else "paper"
            raise ValueError(f"{quantity!r} is not a quantity of this {schema}-schema satellite; its dispersible "
                             f"quantities: {', '.join(self.names)}" + (", and satellite.boom.*.<field>"
                                                                       if self.general else ""))

    def is_factor(self, quantity):
        """True where the quantity is dispersed as a factor of its nominal tensor or pair (nominal 1)."""
        return self.general and quantity.split(".", 1)[1].endswith(_FACTOR_QUANTITIES)

    def nominal(self, quantity):
        """The nominal value of `quantity` (1 for a factor)."""
        self.check(quantity)
        if self.is_factor(quantity):
            return 1.0
        sat = self.satellite
        if not self.general:
            return float(getattr(sat, quantity.split(".", 1)[1]))
        if quantity == "satellite.body.mass":
            return float(sat.body.mass)
        k, field = self._boom_field(quantity)
        value = getattr(sat.booms[k], field)
        return math.nan if value is None else float(value)

    def sample(self, values):
        """The satellite with `values` (quantity -> value) set; validated by its own constructor."""
        sat = self.satellite
        if not values:
            return sat
        if not self.general:
            return replace(sat, **{q.split(".", 1)[1]: v for q, v in values.items()})
        body, booms = sat.body, list(sat.booms)
        for quantity, value in values.items():
            if quantity == "satellite.body.mass":
                body = replace(body, mass=value)
                continue
            if quantity == "satellite.body.inertia":
                body = replace(body, inertia=np.asarray(body.inertia) * value)
                continue
            k, field = self._boom_field(quantity)
            if field == "bending_stiffness":
                value = tuple(float(e) * value for e in booms[k].bending_stiffness)
            booms[k] = replace(booms[k], **{field: value})
        return replace(sat, body=body, booms=tuple(booms))
