"""The plant FMUs against a reference that shares no code with `statespace.plant`.

Source: the finite-element model of the whole satellite
(`statespace.finite_element`: Hermite beam elements, its own eigen-solver),
its lowest modes made into the modal equations

    q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = b_j . u,

integrated by a general ODE solver (scipy's DOP853, rtol 1e-12) with the
inputs held over each communication step, as the FMUs hold them.  The
outputs are read off the finite-element mode vectors
(`tests/fe_reference.py`: tip nodes, element end forces at the roots).
Nothing here uses the exact frequency equations, the plant's rows or its
discretization.

The finite-element error is measured, not assumed: the reference is run at
two meshes, and the FMUs must agree with the fine one within a few times the
change between them (h^4 convergence: the fine mesh's own error is about
1/15 of that change).

Both plant FMUs are checked: the pythonfmu one and the compiled native one,
each for ATS-D in SI with 10 flexible modes, zeta = 1e-3 (their defaults).
"""

import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

pytest.importorskip("fmpy")
from conftest import REPO, require_tool  # noqa: E402
from fmu.master import instantiate, open_fmu  # noqa: E402
from statespace import Satellite  # noqa: E402
from fe_reference import modal_rows  # noqa: E402

MODES, ZETA = 10, 1e-3
DT, STEPS = 0.5, 400                                    # 200 s
SAT = Satellite.ats_d().to_si()
INPUTS = ("torque", "force", "thruster")
OUTPUTS = ("attitude", "rate", "translation", "tip_deflection_1", "tip_deflection_2",
           "root_moment_1", "root_moment_2")


def held_inputs():
    """u_k (steps, 3): a torque pulse pair, a force step and a thruster square wave, N m / N / N."""
    t = np.arange(STEPS) * DT
    torque = np.where((t >= 5) & (t < 25), 2e-3, np.where((t >= 25) & (t < 45), -2e-3, 0.0))
    force = np.where(t >= 60, 1e-3, 0.0)
    thruster = np.where((t // 7) % 2 == 0, 5e-4, -5e-4)
    return np.column_stack([torque, force, thruster])


def finite_element_reference(elements):
    """Outputs (steps, 7) at t_k of the finite-element modal model stepped by DOP853."""
    fe = modal_rows(SAT, elements, MODES, rigid=True)     # translation, rotation, flexible modes
    omega = fe.omega_rad_s
    omega2 = omega**2
    zeta = np.concatenate([[0.0, 0.0], np.full(MODES, ZETA)])
    positions, theta = fe.rows, fe.rows["attitude"]
    gains = np.column_stack([fe.columns[name] for name in INPUTS])
    n = omega.size

    def rates(_, x, u):
        q, dq = x[:n], x[n:]
        return np.concatenate([dq, gains @ u - 2 * zeta * omega * dq - omega2 * q])

    x = np.zeros(2 * n)
    out = np.empty((STEPS, len(OUTPUTS)))
    for k, u in enumerate(held_inputs()):
        q, dq = x[:n], x[n:]
        out[k] = [dq @ theta if name == "rate" else q @ positions[name] for name in OUTPUTS]
        x = solve_ivp(rates, (0.0, DT), x, method="DOP853", rtol=1e-12, atol=1e-30, args=(u,)).y[:, -1]
    return out


def fmu_outputs(path):
    """Outputs (steps, 7) at t_k of an FMU stepped with the same held inputs."""
    fmu = open_fmu(path)
    try:
        slave = instantiate(fmu, "independent")
        try:
            inputs = [fmu.vr(name) for name in INPUTS]
            outputs = [fmu.vr(name) for name in OUTPUTS]
            out = np.empty((STEPS, len(OUTPUTS)))
            for k, u in enumerate(held_inputs()):
                slave.setReal(inputs, list(u))
                out[k] = slave.getReal(outputs)
                slave.doStep(k * DT, DT)
        finally:
            slave.terminate()
            slave.freeInstance()
    finally:
        fmu.close()
    return out


@pytest.fixture(scope="module")
def references():
    return finite_element_reference(100), finite_element_reference(200)


@pytest.fixture(scope="module")
def native_fmu(tmp_path_factory):
    require_tool("cc")
    out = tmp_path_factory.mktemp("native")
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--native", "--out", str(out)], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return out / "flexsat_native_plant.fmu"


def check_against_the_finite_element_model(outputs, references):
    coarse, fine = references
    for j, name in enumerate(OUTPUTS):
        scale = np.abs(fine[:, j]).max()
        assert scale > 0, name
        error = np.abs(outputs[:, j] - fine[:, j]).max() / scale
        mesh_change = np.abs(fine[:, j] - coarse[:, j]).max() / scale
        assert error <= max(3 * mesh_change / 15, 1e-9), (name, error, mesh_change)
        assert error < 1e-4, (name, error)


def test_the_pythonfmu_plant_follows_the_finite_element_model(fmu_dir, references):
    check_against_the_finite_element_model(fmu_outputs(fmu_dir / "flexsat_plant.fmu"), references)


def test_the_native_plant_follows_the_finite_element_model(native_fmu, references):
    check_against_the_finite_element_model(fmu_outputs(native_fmu), references)
