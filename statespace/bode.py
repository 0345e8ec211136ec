"""Bode plots of the modal plant: modes labeled, rigid-body asymptote, truncation orders."""

__all__ = ["plot_bode"]

import numpy as np

from .frequency_response import frequency_response
from .plant import modal_parameters


def plot_bode(systems, output, input, path=None, omega=None, band=None, rigid_inertia=None,
              label_modes=True, title=None, db=False, hz=False, unit=None):
    """Magnitude and phase of one input/output pair for one or several plants.

    Parameters
    ----------
    systems : control.StateSpace or dict of str -> control.StateSpace
        One plant, or label -> plant (e.g. {"2 modes": g2, "20 modes": g20});
        each is evaluated exactly on its own modal grid (or on `omega`).
    output, input : str
    path : str or Path, optional
        Save the figure there.
    band : (float, float), optional
        rad/s.
    rigid_inertia : float, optional
        J: draws the rigid-body asymptote 1 / (J w^2) (torque -> attitude).
    label_modes : bool
        Mark the natural frequencies of the last plant with their mode numbers
        (flexible modes, numbered from 1 after the rigid-body blocks).
    db : bool
        Magnitude in dB (20 log10 |G|) on a linear axis instead of |G| on a log axis.
    hz : bool
        Frequency axis in Hz (omega / 2 pi) instead of rad/s; `omega` and
        `band` stay in rad/s.
    unit : str, optional
        The unit of |G| (output unit per input unit), shown in the magnitude label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control
    if isinstance(systems, control.StateSpace):
        systems = {systems.name or "plant": systems}
    if not isinstance(systems, dict) or not systems:
        raise ValueError(f"systems must be a control.StateSpace or a non-empty dict of label -> "
                         f"control.StateSpace, got {type(systems).__name__}")
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    def x(w):
        return w / (2 * np.pi) if hz else w

    def magnitude(values):
        return 20 * np.log10(values) if db else values

    fig, (ax_mag, ax_phase) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    plot_magnitude = ax_mag.semilogx if db else ax_mag.loglog
    last = None
    for label, system in systems.items():
        o, i = system.output_labels.index(output), system.input_labels.index(input)
        response = frequency_response(system[o, i], omega=omega, band=band)
        values = response.frdata[0, 0]
        plot_magnitude(x(response.omega), magnitude(np.abs(values)), lw=1, label=label)
        ax_phase.semilogx(x(response.omega), np.degrees(np.unwrap(np.angle(values))), lw=1)
        last = (system, response.omega)
    if rigid_inertia is not None and last is not None:
        w = last[1]
        plot_magnitude(x(w), magnitude(1 / (rigid_inertia * w**2)), "k:", lw=1, label="rigid body 1/(J w^2)")
    if label_modes and last is not None:
        omega_n, _ = modal_parameters(last[0])
        o, i = last[0].output_labels.index(output), last[0].input_labels.index(input)
        b = np.asarray(last[0].B)[1::2, i]
        c = np.asarray(last[0].C)[o]
        coupled = np.abs(b * (c[0::2] + c[1::2])) > 1e-12 * np.abs(b * (c[0::2] + c[1::2])).max()
        low, high = last[1][0], last[1][-1]
        rigid = int(np.count_nonzero(omega_n == 0))     # 2 planar, 6 three-axis rigid-body blocks
        for n, (w, seen) in enumerate(zip(omega_n[rigid:], coupled[rigid:]), start=1):
            if seen and low <= w <= high:
                ax_mag.axvline(x(w), color="0.8", lw=0.5, zorder=0)
                ax_mag.annotate(str(n), (x(w), 1.0), xycoords=("data", "axes fraction"),
                                xytext=(0, -10), textcoords="offset points", fontsize=6, ha="center")
    scale = "dB" if db else unit
    ax_mag.set_ylabel(f"|{output} / {input}|" + (f" ({scale})" if scale else ""))
    ax_phase.set_ylabel("phase (deg)")
    ax_phase.set_xlabel("frequency (Hz)" if hz else "frequency (rad/s)")
    ax_mag.grid(True, which="both", lw=0.3)
    ax_phase.grid(True, which="both", lw=0.3)
    ax_mag.legend(fontsize=7)
    fig.suptitle(title or f"{input} -> {output} (exact modal response; grid holds every mode and "
                          f"anti-resonance)", fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
