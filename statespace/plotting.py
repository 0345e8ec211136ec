"""Plots of mode shapes and curvatures, in the style of Frisch's Figures 9-28."""

__all__ = ["plot_mode_shapes"]

import numpy as np


def plot_mode_shapes(modes, path=None, points=401):
    """Plot each mode's shape and curvature over the whole satellite.

    One row per mode: the mass-normalized displacement w(u) and the
    curvature d^2w/du^2 along the axis from the tip of boom 2 to the tip of
    boom 1, with the rigid body shaded.

    Parameters
    ----------
    modes : NaturalModes
    path : str or Path, optional
        Where to save the figure (format from the suffix).
    points : int
        Stations per curve.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    sat = modes.satellite
    units = sat.unit_system
    half = sat.body_radius + sat.boom_length
    u = np.linspace(-half, half, points)
    u = np.union1d(u, [-sat.body_radius, sat.body_radius])
    w, kappa = modes.displacement(u), modes.curvature(u)
    # the body is rigid: its curvature is not a beam quantity, leave a gap
    kappa[:, np.abs(u) < sat.body_radius] = np.nan
    fig, axes = plt.subplots(len(modes), 2, figsize=(10, 1.6 * len(modes) + 0.8),
                             sharex=True, squeeze=False)
    for row, mode in enumerate(modes):
        for ax, values, label in ((axes[row, 0], w[row], "w"), (axes[row, 1], kappa[row], "w''")):
            ax.axvspan(-sat.body_radius, sat.body_radius, color="0.85")
            ax.axhline(0.0, color="0.6", lw=0.5)
            ax.plot(u, values, lw=1.2)
            ax.set_ylabel(label, fontsize=8)
            ax.tick_params(labelsize=7)
        axes[row, 0].set_title(
            f"mode {mode.n} ({mode.family}): lambda L0 = {mode.lambda_L0:.5f}, "
            f"T = {mode.period_s:.4g} s", fontsize=8, loc="left")
    axes[-1, 0].set_xlabel(f"u, station from centre of mass ({units.length})")
    axes[-1, 1].set_xlabel(f"u, station from centre of mass ({units.length})")
    fig.suptitle(f"{sat.name}: mass-normalized mode shapes (left) and curvatures (right)",
                 fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
