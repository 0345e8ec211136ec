"""Plots of mode shapes and curvatures, in the style of Frisch's Figures 9-28."""

__all__ = ["plot_mode_shapes", "plot_general_mode_shapes"]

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


def plot_general_mode_shapes(modes, path=None, points=101):
    """Plot each mode of a general satellite: a 3-D view and its deflections and twist along each boom.

    Left: the undeformed booms (grey) and the deformed ones, with the body's
    translation and every boom's deflection drawn to a common scale (the
    largest displacement is 15 % of the longest boom); cross-bars at five
    stations of each boom turn with its twist, so a twisting boom shows
    even where it does not bend.  Right: the mass-normalized deflections
    u1 (along a1), u2 (along a2) and the twist of each boom against the
    distance from its root.

    Parameters
    ----------
    modes : statespace.general_modes.GeneralModes
    path : str or Path, optional
        Where to save the figure (format from the suffix).
    points : int
        Stations per boom.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    sat = modes.satellite
    from .units import unit_system
    length_unit = unit_system(sat.units).length
    booms = list(sat.booms)
    longest = max(b.length for b in booms)
    fig = plt.figure(figsize=(11, 3.4 * len(modes) + 0.6))
    for row, mode in enumerate(modes):
        shapes = []
        for k, boom in enumerate(booms):
            x = np.linspace(0.0, boom.length, points)
            fields = mode.fields(k, x)
            axes = np.asarray(boom.axes, float)
            local = np.column_stack([fields.axial, fields.deflection[:, 0], fields.deflection[:, 1]])
            shapes.append((boom, x, axes, local @ axes, fields))
        largest = max(max(np.abs(s[3]).max() for s in shapes), float(np.abs(mode.body[:3]).max()), 1e-300)
        scale = 0.15 * longest / largest
        # a twist below 1e-9 of the deflection's rotation scale is round-off, not a motion
        twist_floor = 1e-9 * largest / longest
        ax = fig.add_subplot(len(modes), 2, 2 * row + 1, projection="3d")
        ax.scatter(*(scale * mode.body[:3]), color="k", s=30)
        for boom, x, axes, displacement, fields in shapes:
            line = np.asarray(boom.root, float)[None, :] + x[:, None] * axes[0][None, :]
            ax.plot(*line.T, color="0.7", lw=0.8, ls="--")
            deformed = line + scale * displacement
            ax.plot(*deformed.T, lw=1.4)
            if boom.torsionally_rigid or np.abs(fields.twist).max() <= twist_floor:
                continue
            bar = 0.03 * longest
            for j in np.linspace(0, len(x) - 1, 5).astype(int)[1:]:
                twist = scale * fields.twist[j] / longest
                direction = np.cos(twist) * axes[1] + np.sin(twist) * axes[2]
                ends = deformed[j][None, :] + np.outer([-bar, bar], direction)
                ax.plot(*ends.T, color="0.3", lw=0.8)
        ax.set_title(f"mode {mode.n}: {mode.frequency_hz:.5g} Hz, T = {mode.period_s:.4g} s",
                     fontsize=8, loc="left")
        ax.tick_params(labelsize=6)
        ax.set_xlabel(f"x ({length_unit})", fontsize=7)
        ax.set_ylabel(f"y ({length_unit})", fontsize=7)
        ax.set_zlabel(f"z ({length_unit})", fontsize=7)
        curves = fig.add_subplot(len(modes), 2, 2 * row + 2)
        twist_axis = curves.twinx()
        for boom, x, axes, displacement, fields in shapes:
            first, = curves.plot(x, fields.deflection[:, 0], lw=1.2, label=f"{boom.name} u1")
            curves.plot(x, fields.deflection[:, 1], lw=1.2, ls="--", color=first.get_color(),
                        label=f"{boom.name} u2")
            if np.abs(fields.twist).max() > twist_floor:
                twist_axis.plot(x, fields.twist, lw=0.8, ls=":", color=first.get_color())
        curves.axhline(0.0, color="0.6", lw=0.5)
        curves.set_ylabel("deflection per unit modal coordinate", fontsize=7)
        twist_axis.set_ylabel("twist (rad), dotted", fontsize=7)
        curves.tick_params(labelsize=7)
        twist_axis.tick_params(labelsize=7)
        curves.set_xlabel(f"distance from the boom's root ({length_unit})", fontsize=7)
        curves.legend(fontsize=6, ncol=2)
    fig.suptitle(f"{sat.name}: mass-normalized modes (deformation to scale on the left)", fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
