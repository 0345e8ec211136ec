"""N independent single-axis closed loops stepped together: Monte Carlo of the attitude loop.

`BatchClosedLoop` simulates N copies of the loop of ``scenarios/closed_loop.py``
(`controllers.closed_loop.ClosedLoop` around a modal plant with the blocks
`TriangularIntensity`, `Sensor`, `LinearController`, `TorqueCommand`,
`PWPFModulator`, `OnOffThruster`), each sample with its own satellite,
controller, sensor, reference, modulator, thrusters and disturbance.  One
Python loop runs over the steps; numpy works over the samples and the modes.

Method
------
Plant.  Each sample's continuous plant (from `statespace.plant`, D = 0) is
discretized exactly, mode by mode, by `statespace.discretization.zoh_blocks`
(the one discretization of the project, that of `ClosedLoop`).  The batch
keeps the modal block structure: per sample and block j the transition
Phi_j (2x2) and the input factors Gamma_j b_j of the two inputs used,
``torque`` and ``thruster`` (the ``force`` input is never driven by this
loop); the state is held as positions q and velocities v, arrays of shape
(N, blocks).  An update costs O(N blocks), never a dense (N, nx, nx) product.
Only the outputs needed are formed: ``attitude``, ``root_moment_1``,
``root_moment_2`` (for the reductions) and the recorded ones.

Blocks.  The scalar models' own constructors check every sample's parameters
(a bad value raises their message, prefixed with the sample's index), and
their equations are stepped here on arrays of shape (N,): the same
floating-point operations in the same order, so that a batch of one
reproduces `ClosedLoop` to round-off (the plant's sums run in another order
than ``C @ x`` and ``Ad @ x + Bd @ u``).  The disturbance is evaluated by
`TriangularIntensity.value` itself, a chunk of steps at a time; the sensor
noise of sample i is drawn, a chunk at a time, from
``numpy.random.default_rng(seed_i)``: the same sequence as ``Sensor(...,
seed=seed_i)`` draws one sample per step.  `scalar_blocks` gives the
scalar blocks of one sample, to replay it with `ClosedLoop`.

Step order (that of `ClosedLoop` with the blocks in the scenario's order,
Gauss-Seidel: each block reads what was computed before it in the step).
Step k, t_k = k dt:

1. plant outputs y_k = C x_k (attitude, root moments, recorded outputs);
2. disturbance ``thruster`` = triangular intensity at t_k (0 without one);
3. sensor ``measured_attitude`` = quantize(attitude + bias + std z_k);
4. controller: e = measured_attitude - reference;
   ``torque_command`` = -(C_c x_c + D_c e), x_c <- A_c x_c + B_c e;
5. with ``actuator="pwpf"``: ``command`` = clip(torque_command / max_torque,
   -1, 1); PWPF modulator ``firing`` (Schmitt trigger on its filter, then
   the filter's exact step); on-off thruster pair ``torque`` (level with
   minimum on-time, times thrust and lever arm; impulse, firings, on-time
   accumulated).  With ``actuator="linear"`` the controller's output is the
   plant's ``torque`` directly (no saturation, no thrusters);
6. x_{k+1} = Phi x_k + Gamma (b_torque torque + b_thruster thruster).

Results.  Per sample online reductions over the steps k = 0 .. steps-1
(peaks of |root_moment_1|, |root_moment_2| and |attitude - reference|, total
impulse, firing count, on-time) and, for the chosen signals only, the values
at every `record_every`-th step, arrays of shape (N, ceil(steps /
record_every)): memory is 8 N ceil(steps / record_every) bytes per recorded
signal (bounded by `MAX_RECORDED_VALUES`), plus O(N (blocks + chunk)) for
the loop itself (noise and disturbance are held a chunk of at most 1024
steps at a time), whatever the number of steps.  A sample whose state or
reductions end NaN or infinite (a diverging loop) is flagged in the result's
``finite`` mask; the others are unaffected (every operation is per sample).
"""

__all__ = ["BatchClosedLoop", "BatchResult", "MAX_RECORDED_VALUES"]

import math
import numbers
from dataclasses import dataclass
from types import SimpleNamespace

import control
import numpy as np

from statespace.discretization import zoh_blocks
from statespace.limits import MAX_SIMULATION_STEPS
from statespace.plant import check_modal_plant, modal_parameters
from statespace.validation import count_at_least, positive_number

from .attitude import LinearController
from .sensors import Sensor
from .thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity

#: Recorded values (samples x recorded steps x signals) of one run: 2.5e8, 2 GB of float64.
MAX_RECORDED_VALUES = 250_000_000

#: Steps per chunk of pre-drawn noise and pre-evaluated disturbance (fewer for a large batch: a chunk
#: holds at most _CHUNK_VALUES values per array, 32 MB)
_CHUNK = 1024
_CHUNK_VALUES = 1 << 22

_PLANT_OUTPUTS_NEEDED = ("attitude", "root_moment_1", "root_moment_2")
_PLANT_INPUTS_USED = ("torque", "thruster")
_ACTUATORS = ("pwpf", "linear")
_BLOCK_SIGNALS = {"pwpf": ("thruster", "measured_attitude", "torque_command", "command", "firing", "torque"),
                  "linear": ("thruster", "measured_attitude", "torque")}


@dataclass(frozen=True)
class BatchResult:
    """What a `BatchClosedLoop.run` returns: per-sample reductions and the recorded signals.

    Attributes
    ----------
    time : ndarray, shape (steps_recorded,)
        Times of the recorded steps, t = k dt for k = 0, record_every, ... (s).
    signals : dict of str to ndarray, shape (N, steps_recorded)
        The recorded signals, in their units (rad, rad/s, torque, moment ...);
        also ``result[name]``.
    peak_root_moment_1, peak_root_moment_2 : ndarray, shape (N,)
        Largest |root moment| of boom 1 and boom 2 over the run (moment unit).
    peak_attitude_error : ndarray, shape (N,)
        Largest |attitude - reference| over the run (rad).
    total_impulse : ndarray, shape (N,)
        Impulse of the thruster pair, sum of |force| dt (force unit x s); 0
        with the linear actuator.
    firing_count : ndarray of int, shape (N,)
        Firings of the thruster pair (`OnOffThruster.firings`).
    on_time_s : ndarray, shape (N,)
        Time with a thruster on, dt x steps with a nonzero thruster level (s);
        equal to `controllers.metrics.firing_summary` of ``firing`` when the
        minimum on-time does not exceed dt.
    finite : ndarray of bool, shape (N,)
        False for a sample whose final state or reductions are NaN or
        infinite (a diverging loop): its other entries mean nothing.
    final_state : ndarray, shape (N, nx)
        Plant state after the last step, in the plant's order (q_1, dq_1, ...).
    steps : int
        Steps run.
    """

    time: np.ndarray
    signals: dict
    peak_root_moment_1: np.ndarray
    peak_root_moment_2: np.ndarray
    peak_attitude_error: np.ndarray
    total_impulse: np.ndarray
    firing_count: np.ndarray
    on_time_s: np.ndarray
    finite: np.ndarray
    final_state: np.ndarray
    steps: int

    def __getitem__(self, name):
        return self.signals[name]


class BatchClosedLoop:
    """N independent single-axis attitude loops (plant, sensor, controller, actuator) stepped together.

    Every per-sample parameter is a number (the same for every sample) or
    an array_like of shape (N,); the parameter names of the dict arguments
    are those of the scalar blocks' constructors.

    Parameters
    ----------
    plants : sequence of control.StateSpace, length N >= 1
        Continuous modal plants from `statespace.plant`, D = 0, all with the
        same number of states, the same inputs (with ``torque`` and
        ``thruster``) and the same outputs (with ``attitude``,
        ``root_moment_1``, ``root_moment_2``).
    dt : float
        Step (s), > 0: the controllers' sample time.
    controllers : control.StateSpace or sequence of them, length N
        Discrete SISO controllers with sample time `dt` (e.g.
        ``discrete_controller(pd_controller(...), dt)``), all of the same
        order; one is shared by every sample.  The loop closes as negative
        feedback, torque = -K (measured attitude - reference).
    reference : float or array_like, shape (N,)
        Constant attitude command from t = 0 (rad), finite: 0 holds, else a
        step slew.
    sensor : dict, optional
        ``bias`` (rad, finite), ``noise_std`` (rad, >= 0), ``quantization``
        (rad, >= 0, 0 for none), each a number or shape (N,), and ``seed``:
        None (fresh entropy, as `Sensor`) or a sequence of N seeds (ints >=
        0 or None).  The noise of sample i is that of
        ``Sensor("attitude", ..., seed=seed[i])``.  Default: a perfect sensor.
    actuator : {"pwpf", "linear"}
        ``"pwpf"``: `TorqueCommand`, `PWPFModulator` and `OnOffThruster`
        (then `max_torque`, `pwpf` and `thruster` are required);
        ``"linear"``: the controller's torque drives the plant directly.
    max_torque : float or array_like, shape (N,)
        Torque of the thruster pair for `TorqueCommand` (torque unit), > 0.
    pwpf : dict
        `PWPFModulator` parameters ``gain`` (> 0), ``time_constant_s`` (s, >
        0), ``on_threshold`` (> 0), ``hysteresis`` (in [0, on_threshold]).
    thruster : dict
        `OnOffThruster` parameters ``thrust`` (force unit, > 0),
        ``min_on_time_s`` (s, >= 0, default 0), ``lever_arm`` (length unit,
        finite, default 1); its output is the torque thrust x lever arm.
    disturbance : dict, optional
        `TriangularIntensity` parameters ``peak`` (force unit, > 0),
        ``rise_time_s`` (s, in (0, period_s)), ``period_s`` (s, > 0), on the
        plant's ``thruster`` input.  Default: none.
    record : sequence of str
        Signals recorded: plant outputs and ``thruster``,
        ``measured_attitude``, ``torque`` (and with the PWPF actuator
        ``torque_command``, ``command``, ``firing``).  Default: none.
    record_every : int
        Record every this many steps (>= 1), from step 0.

    Raises
    ------
    ValueError
        Naming the parameter (and the sample) and the accepted range: a
        shape other than () or (N,), a non-finite or out-of-range value,
        dt <= 0, plants of different mode counts or signals, a plant with
        D != 0, a controller of another order or sample time, an unknown
        signal to record.

    Examples
    --------
    >>> from controllers.attitude import discrete_controller, pd_controller
    >>> from statespace import Satellite, plant
    >>> sat = Satellite.ats_d()
    >>> g = plant(sat, modes=4)
    >>> k = discrete_controller(pd_controller(sat.total_inertia, 0.01), 0.1)
    >>> loop = BatchClosedLoop([g, g], 0.1, k, reference=[0.0, 1e-3], actuator="linear",
    ...                        record=("attitude",), record_every=10)
    >>> result = loop.run(1000)
    >>> result["attitude"].shape, bool(result.finite.all())
    ((2, 100), True)
    """

    def __init__(self, plants, dt, controllers, reference=0.0, sensor=None, actuator="pwpf", max_torque=None,
                 pwpf=None, thruster=None, disturbance=None, record=(), record_every=1):
        self.dt = positive_number("dt", dt, unit="s")
        self._set_plants(plants)
        n = self.samples
        if actuator not in _ACTUATORS:
            raise ValueError(f"actuator must be one of {_ACTUATORS}, got {actuator!r}")
        self.actuator = actuator
        self.reference = _per_sample("reference", reference, n, unit="rad")
        self._set_controllers(controllers)
        self._set_sensor({} if sensor is None else sensor)
        self._set_disturbance(disturbance)
        if actuator == "pwpf":
            for name, value in (("max_torque", max_torque), ("pwpf", pwpf), ("thruster", thruster)):
                if value is None:
                    raise ValueError(f"{name} is required with actuator='pwpf' (or use actuator='linear')")
            self._set_pwpf_chain(max_torque, pwpf, thruster)
        else:
            for name, value in (("max_torque", max_torque), ("pwpf", pwpf), ("thruster", thruster)):
                if value is not None:
                    raise ValueError(f"{name} is given but actuator='linear' has no thrusters: drop it or "
                                     f"use actuator='pwpf'")
        self.record_every = count_at_least("record_every", record_every, 1, "steps between recorded samples",
                                           maximum=MAX_SIMULATION_STEPS)
        self._set_record(record)

    # ------------------------------------------------------------------ set-up and validation

    def _set_plants(self, plants):
        if isinstance(plants, control.StateSpace) or isinstance(plants, (str, bytes)):
            raise ValueError("plants must be a sequence of control.StateSpace (one per sample); for one plant "
                             "pass [plant]")
        try:
            plants = list(plants)
        except TypeError:
            raise ValueError(f"plants must be a sequence of control.StateSpace, got {plants!r}") from None
        if not plants:
            raise ValueError("plants must hold at least one plant (N >= 1 samples)")
        first = None
        omegas, zetas, b_cols, c_rows = [], [], [], []
        for i, g in enumerate(plants):
            check_modal_plant(g, f"plants[{i}]")
            if np.any(np.asarray(g.D) != 0):
                raise ValueError(f"plants[{i}] has feed-through (D != 0): the loop needs D = 0, build the plant "
                                 f"without static_correction")
            b = np.asarray(g.B, float)
            if np.any(b[0::2] != 0):
                raise ValueError(f"plants[{i}]: B must act on the velocity states only (the plant's modal form)")
            if first is None:
                first = g
                missing = [s for s in _PLANT_INPUTS_USED if s not in g.input_labels]
                missing += [s for s in _PLANT_OUTPUTS_NEEDED if s not in g.output_labels]
                if missing:
                    raise ValueError(f"plants[0] lacks the signals {missing}: pass plants of statespace.plant "
                                     f"(inputs torque, thruster; outputs attitude, root_moment_1/_2)")
            elif g.nstates != first.nstates:
                raise ValueError(f"plants must all have the same number of modes: plants[{i}] has "
                                 f"{g.nstates // 2} modal blocks, plants[0] has {first.nstates // 2}")
            elif list(g.input_labels) != list(first.input_labels) or \
                    list(g.output_labels) != list(first.output_labels):
                raise ValueError(f"plants must all have the same inputs and outputs: plants[{i}] has "
                                 f"{g.input_labels} / {g.output_labels}, plants[0] {first.input_labels} / "
                                 f"{first.output_labels}")
            omega, zeta = modal_parameters(g)
            omegas.append(omega)
            zetas.append(zeta)
            b_cols.append(b[1::2][:, [g.input_labels.index(s) for s in _PLANT_INPUTS_USED]])
            c_rows.append(np.asarray(g.C, float))
        self.plants = plants
        self.samples = len(plants)
        self.outputs = list(first.output_labels)
        self.blocks = first.nstates // 2
        phi, gamma = [], []
        for i, (omega, zeta) in enumerate(zip(omegas, zetas)):
            try:
                p, q = zoh_blocks(omega, zeta, self.dt)
            except ValueError as reason:
                raise ValueError(f"plants[{i}]: {reason}") from None
            phi.append(p)
            gamma.append(q)
        phi = np.array(phi)                      # (N, blocks, 2, 2)
        gamma = np.array(gamma)                  # (N, blocks, 2)
        b = np.array(b_cols)                     # (N, blocks, 2 inputs)
        self._phi = [np.ascontiguousarray(phi[:, :, r, s]) for r in (0, 1) for s in (0, 1)]
        # Gamma_j b_j of each used input, on the position and velocity rows: (N, blocks) each
        self._gamma_b = {(row, s): np.ascontiguousarray(gamma[:, :, row] * b[:, :, j])
                         for row in (0, 1) for j, s in enumerate(_PLANT_INPUTS_USED)}
        self._c = np.array(c_rows)               # (N, outputs, nx)

    def _set_controllers(self, controllers):
        n = self.samples
        if isinstance(controllers, control.StateSpace):
            controllers = [controllers] * n
        else:
            try:
                controllers = list(controllers)
            except TypeError:
                raise ValueError(f"controllers must be a control.StateSpace or a sequence of {n}, got "
                                 f"{controllers!r}") from None
            if len(controllers) != n:
                raise ValueError(f"controllers must be one control.StateSpace or {n} of them (one per plant), "
                                 f"got {len(controllers)}")
        laws = []
        for i, k in enumerate(controllers):
            if not isinstance(k, control.StateSpace):
                raise ValueError(f"controllers[{i}] must be a discrete control.StateSpace (discrete_controller), "
                                 f"got {type(k).__name__}")
            law = _sample(i, LinearController, k)
            if not (isinstance(k.dt, numbers.Real) and not isinstance(k.dt, bool)
                    and abs(k.dt - self.dt) <= 1e-12 * self.dt):
                raise ValueError(f"controllers[{i}] has sample time {k.dt!r} s, the loop's dt is {self.dt!r} s: "
                                 f"they must be equal")
            if laws and law.a.shape != laws[0].a.shape:
                raise ValueError(f"controllers must all be of the same order: controllers[{i}] has "
                                 f"{law.a.shape[0]} states, controllers[0] {laws[0].a.shape[0]}")
            for name, m in (("A", law.a), ("B", law.b), ("C", law.c), ("D", law.d)):
                if not np.all(np.isfinite(m)):
                    raise ValueError(f"controllers[{i}]: {name} must be finite")
            laws.append(law)
        self.controllers = controllers
        self._ka = np.array([law.a for law in laws])            # (N, nc, nc)
        self._kb = np.array([law.b for law in laws])            # (N, nc)
        self._kc = np.array([law.c for law in laws])            # (N, nc)
        self._kd = np.array([law.d for law in laws])            # (N,)
        self._order = self._ka.shape[1]

    def _set_sensor(self, sensor):
        n = self.samples
        _check_keys("sensor", sensor, ("bias", "noise_std", "quantization", "seed"))
        self.sensor_bias = _per_sample("sensor bias", sensor.get("bias", 0.0), n, unit="rad")
        self.sensor_noise_std = _per_sample("sensor noise_std", sensor.get("noise_std", 0.0), n, low=0.0,
                                            unit="rad")
        self.sensor_quantization = _per_sample("sensor quantization", sensor.get("quantization", 0.0), n,
                                               low=0.0, unit="rad")
        seed = sensor.get("seed")
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (numbers.Integral, str, bytes)):
            raise ValueError(f"sensor seed must be None or a sequence of {n} seeds (one per sample, ints >= 0 "
                             f"or None): one seed for all would give every sample the same noise")
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"sensor seed must hold {n} seeds (one per sample), got {len(seeds)}")
            for i, s in enumerate(seeds):
                if s is not None and (isinstance(s, bool) or not isinstance(s, numbers.Integral) or s < 0):
                    raise ValueError(f"sensor seed[{i}] must be an integer >= 0 or None, got {s!r}")
        self.sensor_seed = seeds
        for i in range(n):
            _sample(i, Sensor, "attitude", bias=float(self.sensor_bias[i]),
                    noise_std=float(self.sensor_noise_std[i]), quantization=float(self.sensor_quantization[i]),
                    seed=seeds[i])

    def _set_disturbance(self, disturbance):
        self.disturbance = None
        if disturbance is None:
            return
        n = self.samples
        _check_keys("disturbance", disturbance, ("peak", "rise_time_s", "period_s"), required=True)
        values = {key: _per_sample(f"disturbance {key}", disturbance[key], n, low=0.0, low_open=True,
                                   unit="" if key == "peak" else "s")
                  for key in ("peak", "rise_time_s", "period_s")}
        for i in range(n):
            _sample(i, TriangularIntensity, float(values["peak"][i]), float(values["rise_time_s"][i]),
                    float(values["period_s"][i]))
        # the model's own attributes, as arrays: TriangularIntensity.value works on them unchanged
        self.disturbance = SimpleNamespace(**values)

    def _set_pwpf_chain(self, max_torque, pwpf, thruster):
        n = self.samples
        self.max_torque = _per_sample("max_torque", max_torque, n, low=0.0, low_open=True)
        _check_keys("pwpf", pwpf, ("gain", "time_constant_s", "on_threshold", "hysteresis"), required=True)
        p = {key: _per_sample(f"pwpf {key}", pwpf[key], n, low=0.0, low_open=key != "hysteresis")
             for key in ("gain", "time_constant_s", "on_threshold", "hysteresis")}
        _check_keys("thruster", thruster, ("thrust", "min_on_time_s", "lever_arm"))
        if "thrust" not in thruster:
            raise ValueError("thruster must give 'thrust' (force of each thruster of the pair, > 0)")
        t = {"thrust": _per_sample("thruster thrust", thruster["thrust"], n, low=0.0, low_open=True),
             "min_on_time_s": _per_sample("thruster min_on_time_s", thruster.get("min_on_time_s", 0.0), n,
                                          low=0.0, unit="s"),
             "lever_arm": _per_sample("thruster lever_arm", thruster.get("lever_arm", 1.0), n)}
        decay = np.empty(n)
        for i in range(n):
            _sample(i, TorqueCommand, float(self.max_torque[i]))
            modulator = _sample(i, PWPFModulator, *(float(p[key][i]) for key in
                                                    ("gain", "time_constant_s", "on_threshold", "hysteresis")))
            _sample(i, OnOffThruster, float(t["thrust"][i]), min_on_time_s=float(t["min_on_time_s"][i]),
                    lever_arm=float(t["lever_arm"][i]))
            decay[i] = math.exp(-self.dt / modulator.time_constant_s)     # as PWPFModulator.step computes it
        self.pwpf = p
        self.thruster = t
        self._pwpf_decay = decay
        self._off_threshold = p["on_threshold"] - p["hysteresis"]
        # OnOffThruster holds a firing while on_for < min_on_time_s - 1e-9 dt
        self._hold_below = t["min_on_time_s"] - 1e-9 * self.dt

    def _set_record(self, record):
        if record is None:
            record = ()
        elif isinstance(record, str):
            record = (record,)
        try:
            record = list(record)
        except TypeError:
            raise ValueError(f"record must be a sequence of signal names, got {record!r}") from None
        available = self.outputs + list(_BLOCK_SIGNALS[self.actuator])
        unknown = [r for r in record if r not in available]
        if unknown:
            raise ValueError(f"unknown signals to record: {unknown}; available: {available}")
        if len(set(record)) != len(record):
            raise ValueError(f"record names a signal twice: {record}")
        self.record = record
        needed = list(_PLANT_OUTPUTS_NEEDED) + [r for r in record if r in self.outputs
                                                and r not in _PLANT_OUTPUTS_NEEDED]
        self._needed = needed
        rows = [self.outputs.index(s) for s in needed]
        c = self._c[:, rows, :]                                       # (N, needed, nx)
        self._cq = np.ascontiguousarray(c[:, :, 0::2])               # on the positions
        cv = np.ascontiguousarray(c[:, :, 1::2])                     # on the velocities
        self._cv = cv if np.any(cv != 0) else None

    # ------------------------------------------------------------------ scalar replay

    def scalar_blocks(self, i):
        """The scalar blocks of sample `i`, in the loop's order, for `ClosedLoop` (``ClosedLoop(plants[i], dt, ...)``).

        Parameters
        ----------
        i : int
            Sample index, 0 .. N-1.

        Returns
        -------
        list
            [`TriangularIntensity` (if any), `Sensor`, `LinearController`]
            and, with the PWPF actuator, [`TorqueCommand`, `PWPFModulator`,
            `OnOffThruster`], fresh (reset) objects.
        """
        i = count_at_least("i", i, 0, "sample index", maximum=self.samples - 1)
        blocks = []
        if self.disturbance is not None:
            d = self.disturbance
            blocks.append(TriangularIntensity(float(d.peak[i]), float(d.rise_time_s[i]), float(d.period_s[i]),
                                              output="thruster"))
        blocks.append(Sensor("attitude", bias=float(self.sensor_bias[i]), noise_std=float(self.sensor_noise_std[i]),
                             quantization=float(self.sensor_quantization[i]), seed=self.sensor_seed[i]))
        r = float(self.reference[i])
        output = "torque_command" if self.actuator == "pwpf" else "torque"
        blocks.append(LinearController(self.controllers[i], measurement="measured_attitude",
                                       reference=(lambda t: r) if r else None, output=output))
        if self.actuator == "pwpf":
            p, t = self.pwpf, self.thruster
            blocks += [TorqueCommand(float(self.max_torque[i])),
                       PWPFModulator(float(p["gain"][i]), float(p["time_constant_s"][i]),
                                     float(p["on_threshold"][i]), float(p["hysteresis"][i])),
                       OnOffThruster(float(t["thrust"][i]), min_on_time_s=float(t["min_on_time_s"][i]),
                                     lever_arm=float(t["lever_arm"][i]), output="torque")]
        return blocks

    # ------------------------------------------------------------------ the run

    def run(self, steps, x0=None):
        """Run every sample `steps` steps from plant state `x0` (default rest), controllers and blocks reset.

        Parameters
        ----------
        steps : int
            1 .. `statespace.limits.MAX_SIMULATION_STEPS`.
        x0 : array_like, shape (N, nx) or (nx,), optional
            Initial plant states (the plant's order), finite.

        Returns
        -------
        BatchResult

        Raises
        ------
        ValueError
            For bad arguments, or when the recorded values would exceed
            `MAX_RECORDED_VALUES`.  A diverging sample does not raise: it is
            flagged in ``BatchResult.finite``.
        """
        steps = count_at_least("steps", steps, 1, "fixed steps of the run", maximum=MAX_SIMULATION_STEPS)
        n, m, dt = self.samples, self.blocks, self.dt
        every = self.record_every
        recorded = (steps - 1) // every + 1
        if n * recorded * len(self.record) > MAX_RECORDED_VALUES:
            raise ValueError(f"record: {n} samples x {recorded} steps x {len(self.record)} signals exceed the "
                             f"{MAX_RECORDED_VALUES:.3g} values one run may record (MAX_RECORDED_VALUES): record "
                             f"fewer signals or raise record_every (now {every})")
        q, v = self._initial_state(x0)
        chunk = max(1, min(_CHUNK, _CHUNK_VALUES // n))
        phi11, phi12, phi21, phi22 = self._phi
        gq_t, gq_d = self._gamma_b[0, "torque"], self._gamma_b[0, "thruster"]
        gv_t, gv_d = self._gamma_b[1, "torque"], self._gamma_b[1, "thruster"]
        cq, cv = self._cq, self._cv
        ka, kb, kc, kd = self._ka, self._kb, self._kc, self._kd
        first_order = self._order == 1
        if first_order:
            ka1, kb1, kc1 = ka[:, 0, 0], kb[:, 0], kc[:, 0]
        xc = np.zeros((n, self._order))
        xc1 = np.zeros(n)
        reference, bias = self.reference, self.sensor_bias
        noise_std, quant = self.sensor_noise_std, self.sensor_quantization
        noisy = np.flatnonzero(noise_std != 0)
        quantized = bool(np.any(quant != 0))
        quant_step = np.where(quant != 0, quant, 1.0)
        rngs = {int(i): np.random.default_rng(self.sensor_seed[i]) for i in noisy}
        pwpf = self.actuator == "pwpf"
        if pwpf:
            max_torque = self.max_torque
            gain, decay = self.pwpf["gain"], self._pwpf_decay
            on, off = self.pwpf["on_threshold"], self._off_threshold
            thrust, arm, hold_below = self.thruster["thrust"], self.thruster["lever_arm"], self._hold_below
            holds = bool(np.any(hold_below > 0))
            pwpf_filter = np.zeros(n)
            trigger = np.zeros(n)
            level = np.zeros(n)
            on_for = np.zeros(n)
            impulse = np.zeros(n)
            firings = np.zeros(n, np.int64)
            on_steps = np.zeros(n, np.int64)
        else:
            impulse, firings, on_steps = np.zeros(n), np.zeros(n, np.int64), np.zeros(n, np.int64)
        peak_rm1, peak_rm2, peak_error = np.zeros(n), np.zeros(n), np.zeros(n)
        data = {name: np.empty((n, recorded)) for name in self.record}
        plant_recorded = [(name, self._needed.index(name)) for name in self.record if name in self._needed]
        block_recorded = [name for name in self.record if name not in self._needed]
        zeros = np.zeros(n)
        disturbed = self.disturbance is not None
        # a diverging sample overflows quietly: it is flagged in `finite` at the end
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            for start in range(0, steps, chunk):
                stop = min(start + chunk, steps)
                # the disturbance at t_k = k dt (TriangularIntensity's own clock), and the noise, by chunks
                if disturbed:
                    dist = TriangularIntensity.value(self.disturbance, np.arange(start, stop)[:, None] * dt)
                noise = np.zeros((stop - start, n)) if noisy.size else None
                for i in noisy:
                    noise[:, i] = noise_std[i] * rngs[int(i)].standard_normal(stop - start)
                for k in range(start, stop):
                    # 1. plant outputs
                    y = np.einsum("nom,nm->no", cq, q)
                    if cv is not None:
                        y += np.einsum("nom,nm->no", cv, v)
                    attitude = y[:, 0]
                    # 2. disturbance
                    d = dist[k - start] if disturbed else zeros
                    # 3. sensor
                    measured = attitude + bias
                    if noise is not None:
                        measured = measured + noise[k - start]
                    if quantized:
                        measured = np.where(quant != 0, quant * np.round(measured / quant_step), measured)
                    # 4. controller, e = measurement - reference
                    e = measured - reference
                    if first_order:
                        u = kc1 * xc1 + kd * e
                        xc1 = ka1 * xc1 + kb1 * e
                    else:
                        u = np.einsum("ni,ni->n", kc, xc) + kd * e
                        xc = np.einsum("nij,nj->ni", ka, xc) + kb * e[:, None]
                    torque_command = -u
                    # 5. actuator
                    if pwpf:
                        command = np.clip(torque_command / max_torque, -1.0, 1.0)
                        # Schmitt trigger on the filter, then the filter's exact step with the firing held
                        x = pwpf_filter
                        release = (trigger != 0) & (trigger * x < off)
                        trigger = np.where(release, 0.0, trigger)
                        idle = trigger == 0
                        trigger = np.where(idle & (x >= on), 1.0, np.where(idle & (x <= -on), -1.0, trigger))
                        firing = trigger
                        target = gain * (command - firing)
                        pwpf_filter = target + (pwpf_filter - target) * decay
                        # the on-off thruster pair
                        wanted = np.sign(firing)
                        change = wanted != level
                        if holds:
                            change &= ~((level != 0) & (on_for < hold_below))
                        firings += change & (wanted != 0)
                        level = np.where(change, wanted, level)
                        on_for = np.where(change, 0.0, on_for)
                        lit = level != 0
                        on_for = np.where(lit, on_for + dt, on_for)
                        on_steps += lit
                        mean = level * thrust
                        impulse += np.abs(mean) * dt
                        torque = mean * arm
                    else:
                        torque = torque_command
                    # reductions and records
                    np.maximum(peak_rm1, np.abs(y[:, 1]), out=peak_rm1)
                    np.maximum(peak_rm2, np.abs(y[:, 2]), out=peak_rm2)
                    np.maximum(peak_error, np.abs(attitude - reference), out=peak_error)
                    if k % every == 0:
                        column = k // every
                        for name, j in plant_recorded:
                            data[name][:, column] = y[:, j]
                        if block_recorded:
                            signals = {"thruster": d, "measured_attitude": measured, "torque": torque}
                            if pwpf:
                                signals.update(torque_command=torque_command, command=command, firing=firing)
                            for name in block_recorded:
                                data[name][:, column] = signals[name]
                    # 6. plant update, the inputs held over the step
                    if disturbed:
                        q, v = (phi11 * q + phi12 * v + (gq_t * torque[:, None] + gq_d * d[:, None]),
                                phi21 * q + phi22 * v + (gv_t * torque[:, None] + gv_d * d[:, None]))
                    else:
                        q, v = (phi11 * q + phi12 * v + gq_t * torque[:, None],
                                phi21 * q + phi22 * v + gv_t * torque[:, None])
        if first_order:
            xc = xc1[:, None]
        state = np.empty((n, 2 * m))
        state[:, 0::2], state[:, 1::2] = q, v
        total_impulse = impulse if pwpf else np.zeros(n)
        finite = (np.all(np.isfinite(state), axis=1) & np.all(np.isfinite(xc), axis=1) & np.isfinite(peak_rm1)
                  & np.isfinite(peak_rm2) & np.isfinite(peak_error) & np.isfinite(total_impulse))
        if pwpf:
            finite &= np.isfinite(pwpf_filter)
        return BatchResult(time=np.arange(recorded) * every * dt, signals=data, peak_root_moment_1=peak_rm1,
                           peak_root_moment_2=peak_rm2, peak_attitude_error=peak_error,
                           total_impulse=total_impulse, firing_count=firings, on_time_s=on_steps * dt,
                           finite=finite, final_state=state, steps=steps)

    def _initial_state(self, x0):
        n, nx = self.samples, 2 * self.blocks
        if x0 is None:
            return np.zeros((n, self.blocks)), np.zeros((n, self.blocks))
        try:
            x = np.array(x0, float)
        except (TypeError, ValueError):
            raise ValueError(f"x0 must be an array of shape ({n}, {nx}) or ({nx},) of finite numbers, "
                             f"got {x0!r}") from None
        if x.shape == (nx,):
            x = np.broadcast_to(x, (n, nx))
        if x.shape != (n, nx) or not np.all(np.isfinite(x)):
            raise ValueError(f"x0 must be an array of shape ({n}, {nx}) or ({nx},) of finite numbers (the plant "
                             f"states), got shape {x.shape}" + ("" if np.all(np.isfinite(x)) else " with NaN or inf"))
        return np.array(x[:, 0::2]), np.array(x[:, 1::2])


def _sample(i, model, *args, **kwargs):
    """`model(*args, **kwargs)`, its ValueError prefixed with the sample index."""
    try:
        return model(*args, **kwargs)
    except ValueError as reason:
        raise ValueError(f"sample {i}: {reason}") from None


def _check_keys(name, mapping, keys, required=False):
    if not isinstance(mapping, dict):
        raise ValueError(f"{name} must be a dict with keys {list(keys)}, got {mapping!r}")
    unknown = [key for key in mapping if key not in keys]
    if unknown:
        raise ValueError(f"{name}: unknown parameters {unknown}; accepted: {list(keys)}")
    if required:
        missing = [key for key in keys if key not in mapping]
        if missing:
            raise ValueError(f"{name}: missing parameters {missing} (needs {list(keys)})")


def _per_sample(name, value, n, low=None, low_open=False, unit=""):
    """`value` as a float array of shape (n,): a number broadcast, or one per sample; finite, >= / > `low`."""
    unit = f" {unit}" if unit else ""
    accepted = "finite" if low is None else f"in {'(' if low_open else '['}{low:g}, inf){unit}, finite"
    try:
        array = np.array(value, float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an array of {n} numbers (one per sample), "
                         f"got {value!r}") from None
    if array.shape == ():
        array = np.full(n, float(array))
    elif array.shape != (n,):
        raise ValueError(f"{name} must be a number or an array of shape ({n},) (one per sample), "
                         f"got shape {array.shape}")
    bad = ~np.isfinite(array)
    if low is not None:
        bad |= (array <= low) if low_open else (array < low)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} = {float(array[i])!r}{unit} (sample {i}) is out of range: "
                         f"accepted range is {accepted}")
    return array
