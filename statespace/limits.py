"""Upper bounds on every count and size a caller can ask for, checked before any work.

Each bound keeps one request within seconds and within the memory of an
ordinary workstation; a request past it raises `ValueError` naming the
parameter, its value and the accepted range, instead of running for hours
or asking numpy for hundreds of GiB.  The scripts, the FMU builders and the
FMUs use these same numbers.

MAX_MODES : int
    Flexible modes kept in one plant or FMU (2000: a plant of 4004 states,
    whose dense A takes 128 MB).
MAX_MODE_SET : int
    Flexible modes in one set of natural modes (`natural_modes`, the
    modes summed by a static correction, a resonance survey's model):
    10,000, found in about 0.3 s.
MAX_FREQUENCY_POINTS : int
    Frequencies in one frequency response (1e6: 16 MB per input/output pair).
MAX_RESPONSE_VALUES : int
    Complex values (outputs x inputs x frequencies) in one frequency
    response, 2e7 (320 MB).
MAX_SIMULATION_STEPS : int
    Fixed steps in one closed-loop simulation or co-simulation (1e7: 116 days
    at 1 s, 11.6 days at 0.1 s; each recorded signal takes 80 MB).
MAX_STATIONS : int
    Named output stations of one plant or FMU.
MAX_SATELLITE_FILE_BYTES : int
    Size of a satellite description file (1 MiB; a real one has a few
    hundred bytes).
MAX_HARMONICS : int
    Fourier harmonics of one periodic forcing (1e5: the response over a
    period then costs modes x harmonics x samples operations).
MAX_BOOMS : int
    Booms of one satellite of the general schema (20: the exact solver
    holds every member's entry map over the assembled matrix, which grows
    as the cube of the boom count: 25 MB at 20 booms with torsion).
MAX_GENERAL_MODE_WORK : int
    Flexible modes times the square of the assembled matrix order
    (6 + the booms' tip DOFs) in one call of the general exact solver,
    1.6e7: it holds about 64 bytes per mode and matrix entry at once, so at
    most about 1 GB.  Four booms with torsion (order 26) reach the 10,000 of
    `MAX_MODE_SET`; 20 such booms (order 106) allow 1423 modes.
MAX_ELEMENTS_PER_BOOM : int
    Beam elements per boom of the finite-element model (2000 take 1-2 s;
    at 10,000 its stiffness matrix is too ill conditioned to resolve the
    rigid-body modes).
"""

__all__ = ["MAX_MODES", "MAX_MODE_SET", "MAX_FREQUENCY_POINTS", "MAX_RESPONSE_VALUES", "MAX_SIMULATION_STEPS",
           "MAX_STATIONS", "MAX_ELEMENTS_PER_BOOM", "MAX_BOOMS", "MAX_GENERAL_MODE_WORK",
           "MAX_HARMONICS", "MAX_SATELLITE_FILE_BYTES"]

MAX_MODES = 2000
MAX_MODE_SET = 10_000
MAX_FREQUENCY_POINTS = 1_000_000
MAX_RESPONSE_VALUES = 20_000_000
MAX_SIMULATION_STEPS = 10_000_000
MAX_STATIONS = 100
MAX_ELEMENTS_PER_BOOM = 2000
MAX_BOOMS = 20
MAX_GENERAL_MODE_WORK = 16_000_000
MAX_HARMONICS = 100_000
MAX_SATELLITE_FILE_BYTES = 1 << 20

