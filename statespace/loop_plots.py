"""Loop plots for attitude-control design: Bode of L, |S| and |T|, Nichols, Nyquist, poles and zeros.

Every plot is drawn from a `statespace.loop_analysis.LoopAnalysis`
(continuous `analyze_loop` or sampled `analyze_sampled_loop`): its grid
``analysis.omega`` is the plant's modal grid, which holds every modal
frequency, half-power point and anti-resonance, so no lightly damped peak
falls between plotted points (python-control's default grids miss them).
The refined crossovers of the analysis are merged into the plotted curves,
so each curve passes exactly through the crossovers it marks.

Each function draws with matplotlib's Agg backend (unless another backend
is already in use), saves the figure to `path` and returns `path`.  The pure
helpers `critical_crossover`, `mode_labels` and `pole_zero` compute what the
plots show.
"""

__all__ = ["plot_loop", "plot_sensitivity", "plot_nichols", "plot_nyquist", "plot_pole_zero",
           "critical_crossover", "mode_labels", "pole_zero"]

import textwrap
from pathlib import Path

import numpy as np

#: labels of modes closer than this relative frequency gap are merged into one ("modes 3,4")
MODE_LABEL_TOLERANCE = 0.05


# ---------------------------------------------------------------------------
# pure helpers

def critical_crossover(analysis):
    """The gain crossover that sets the phase margin.

    Parameters
    ----------
    analysis : statespace.loop_analysis.LoopAnalysis

    Returns
    -------
    statespace.loop_analysis.Crossover or None
        The gain crossover of smallest phase margin (its ``margin`` is
        ``analysis.phase_margin_deg``), None if |L| never crosses 1.
    """
    if not analysis.gain_crossovers:
        return None
    return min(analysis.gain_crossovers, key=lambda c: c.margin)


def mode_labels(frequencies, numbers=None, tolerance=MODE_LABEL_TOLERANCE):
    """Labels of modal frequencies, modes closer than `tolerance` (relative) merged into one label.

    Two lightly damped modes a fraction of a percent apart (a symmetric and
    an antisymmetric mode of a long boom, a repeated frequency) would
    otherwise write their numbers on top of each other.

    Parameters
    ----------
    frequencies : array_like
        Modal frequencies (any unit), > 0.
    numbers : sequence of int, optional
        The mode numbers, as `frequencies` (default 1, 2, ...).
    tolerance : float
        A mode joins the group of the previous one (in increasing frequency)
        when (w - w_previous) / w_previous < tolerance.

    Returns
    -------
    list of (float, str, tuple of int)
        Per group, in increasing frequency: where to write the label (the
        geometric mean of the group's frequencies), the label ("mode 3" or
        "modes 3,4") and the mode numbers of the group.
    """
    w = np.asarray(frequencies, float).reshape(-1)
    numbers = list(range(1, w.size + 1)) if numbers is None else [int(n) for n in numbers]
    if len(numbers) != w.size:
        raise ValueError(f"numbers must give one mode number per frequency: {len(numbers)} numbers for "
                         f"{w.size} frequencies")
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("frequencies must be finite and > 0")
    if not tolerance >= 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance!r}")
    order = np.argsort(w, kind="stable")
    groups = []
    for k in order:
        if groups and (w[k] - groups[-1][-1][0]) / groups[-1][-1][0] < tolerance:
            groups[-1].append((w[k], numbers[k]))
        else:
            groups.append([(w[k], numbers[k])])
    labels = []
    for group in groups:
        values = np.array([g[0] for g in group])
        members = tuple(g[1] for g in group)
        text = (f"mode {members[0]}" if len(members) == 1
                else "modes " + ",".join(str(n) for n in members))
        where = values[0] if values.size == 1 else np.exp(np.mean(np.log(values)))
        labels.append((float(where), text, members))
    return labels


def _label_rows(positions, gap, most=3):
    """Row (0 .. `most` - 1) for each label at sorted `positions` (axis units), or None.

    A label closer than `gap` to the previous one in its row goes one row down; a label that finds
    no free row in `most` rows gets None (it is left out rather than printed over another).
    """
    rows, last = [], {}
    for x in positions:
        row = next((r for r in range(most) if r not in last or x - last[r] >= gap), None)
        rows.append(row)
        if row is not None:
            last[row] = x
    return rows


def pole_zero(system, output=None, input=None):
    """Poles and zeros (rad/s, complex) of one pair of a modal plant, or of any state-space system.

    For a plant in modal form (`statespace.plant`) no polynomial is formed:
    the poles are those of the 2x2 blocks the pair both drives and sees
    (``modal_parameters``: s = -zeta w +- j w sqrt(1 - zeta^2), double at 0
    for a rigid-body block) and the zeros are the pair's undamped
    anti-resonances +- j w_z (``anti_resonances``), where the undamped
    response vanishes; with light damping the zeros move left by about
    zeta w_z, which the plot does not show.  Any other system (a closed
    loop) gets the eigenvalues of A and python-control's transmission zeros
    (a generalized eigenvalue problem, not polynomial roots).

    Parameters
    ----------
    system : control.StateSpace
        A SISO pair ``plant[o, i]``, a plant with `output` and `input`
        given, or a closed loop.
    output, input : str, optional
        The pair of a multi-input, multi-output plant.

    Returns
    -------
    poles, zeros : ndarray of complex
        Upper half-plane and real ones only (conjugates implied), sorted by
        modulus.
    """
    import control
    from .frequency_response import anti_resonances, check_signal
    from .plant import modal_parameters
    if not isinstance(system, control.StateSpace):
        raise ValueError(f"system must be a control.StateSpace, got {type(system).__name__}")
    if output is not None or input is not None:
        if output is None or input is None:
            raise ValueError("give both output and input, or neither (a SISO system)")
        system = system[check_signal(system, "output", output), check_signal(system, "input", input)]
    if system.ninputs != 1 or system.noutputs != 1:
        raise ValueError(f"system must be SISO (or give output and input), got {system.noutputs} outputs "
                         f"and {system.ninputs} inputs")
    try:
        w_n, zeta = modal_parameters(system)
    except ValueError:
        w_n = None
    if w_n is not None:
        b = np.asarray(system.B, float)[1::2, 0]
        c = np.asarray(system.C, float)[0]
        residue = np.abs(c[0::2] * b) + np.abs(c[1::2] * b)
        coupled = residue > 1e-12 * residue.max() if residue.size and residue.max() > 0 else residue > 0
        w, z = w_n[coupled], zeta[coupled]
        poles = np.concatenate([np.zeros(2 * int(np.count_nonzero(w == 0)), complex),
                                (-z * w + 1j * w * np.sqrt(np.clip(1 - z**2, 0, None)))[w > 0]])
        zeros = 1j * anti_resonances(system, system.output_labels[0], system.input_labels[0])
    else:
        poles = np.linalg.eigvals(np.asarray(system.A, float)) if system.nstates else np.zeros(0, complex)
        zeros = np.asarray(system.zeros(), complex) if system.nstates else np.zeros(0, complex)
    keep = lambda p: np.sort_complex(p[p.imag >= -1e-12 * np.maximum(np.abs(p), 1e-300)])  # noqa: E731
    poles, zeros = keep(np.asarray(poles, complex)), keep(np.asarray(zeros, complex))
    return poles[np.argsort(np.abs(poles), kind="stable")], zeros[np.argsort(np.abs(zeros), kind="stable")]


# ---------------------------------------------------------------------------
# drawing helpers

def _pyplot():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    """Lay out, save at 120 dpi and close; returns `path` (a Path)."""
    import matplotlib.pyplot as plt
    path = Path(path)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _suptitle(fig, text):
    """The figure's title at 9 points, wrapped to its width (about 13 characters per inch)."""
    fig.suptitle(textwrap.fill(text, width=max(40, int(13 * fig.get_figwidth()))), fontsize=9)


def _check_analysis(analysis):
    from .loop_analysis import LoopAnalysis
    if not isinstance(analysis, LoopAnalysis):
        raise ValueError(f"analysis must be a statespace.loop_analysis.LoopAnalysis (from analyze_loop or "
                         f"analyze_sampled_loop), got {type(analysis).__name__}")


def _crossover_value(c):
    return c.gain * np.exp(1j * np.radians(c.phase_deg))


def _curve(analysis):
    """(omega, L) of the grid with every refined crossover inserted in frequency order."""
    w = [np.asarray(analysis.omega, float)]
    values = [np.asarray(analysis.loop, complex)]
    crossings = tuple(analysis.gain_crossovers) + tuple(analysis.phase_crossovers)
    if crossings:
        w.append(np.array([c.omega_rad_s for c in crossings]))
        values.append(np.array([_crossover_value(c) for c in crossings]))
    w, values = np.concatenate(w), np.concatenate(values)
    order = np.argsort(w, kind="stable")
    return w[order], values[order]


def _phase_360(values):
    """Phase of `values` in degrees, wrapped to [-360, 0): -180 deg is the critical phase."""
    return (np.degrees(np.angle(values)) % 360.0) - 360.0


def _broken(x, y, jump=180.0):
    """`x`, `y` with NaN inserted where `y` jumps by more than `jump` (a phase wrap: no vertical line)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    cut = np.flatnonzero(np.abs(np.diff(y)) > jump) + 1
    return np.insert(x, cut, np.nan), np.insert(y, cut, np.nan)


def _db(x):
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.abs(x))


def _margin_text(analysis):
    def number(value, unit, fmt=".3g"):
        return "none (inf)" if not np.isfinite(value) else f"{value:{fmt}} {unit}"
    peak = analysis.sensitivity_peak
    return (f"GM {number(analysis.gain_margin_db, 'dB')}\n"
            f"PM {number(analysis.phase_margin_deg, 'deg')}\n"
            f"delay margin {number(analysis.delay_margin_s, 's', '.4g')}\n"
            f"peak |S| {peak:.3g} ({20 * np.log10(peak):.2g} dB)")


def _x(w, hz):
    return np.asarray(w, float) / (2 * np.pi) if hz else np.asarray(w, float)


def _frequency_label(hz):
    return "frequency (Hz)" if hz else "frequency (rad/s)"


# ---------------------------------------------------------------------------
# the plots

def plot_loop(analysis, path, title=None, db=True, hz=False, modes=None):
    """Bode plot of the loop L = K P with its crossovers, margins and modes.

    Parameters
    ----------
    analysis : statespace.loop_analysis.LoopAnalysis
        From `analyze_loop` or `analyze_sampled_loop`.
    path : str or Path
        Where the PNG is saved.
    title : str, optional
    db : bool
        |L| in dB on a linear axis (default), else |L| on a log axis.
    hz : bool
        Frequency axis in Hz instead of rad/s.
    modes : sequence of int, optional
        Numbers of the flexible modes to label (``analysis.modal_margins``
        numbering, e.g. the antisymmetric ones that torque -> attitude
        sees); default every mode in ``analysis.modal_margins``.  Labels of
        modes closer than `MODE_LABEL_TOLERANCE` are merged (`mode_labels`)
        and neighbouring labels are staggered.

    Returns
    -------
    Path
        `path`.

    Notes
    -----
    Every gain crossover is marked (circles at 0 dB, and on the phase at its
    phase), the critical one (smallest phase margin, `critical_crossover`)
    by a red star with its margin written; phase crossovers by squares at
    -180 deg.  The phase is wrapped to [-360, 0) deg, so the critical phase
    is the -180 deg line.
    """
    _check_analysis(analysis)
    plt = _pyplot()
    w, loop = _curve(analysis)
    fig, (ax_mag, ax_phase) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    x = _x(w, hz)
    if db:
        ax_mag.semilogx(x, _db(loop), lw=0.9, color="C0", label="|L| = |K P|", gid="loop_magnitude")
        unity, ylabel = 0.0, "|L| (dB)"
    else:
        ax_mag.loglog(x, np.abs(loop), lw=0.9, color="C0", label="|L| = |K P|", gid="loop_magnitude")
        unity, ylabel = 1.0, "|L| (-)"
    ax_mag.axhline(unity, color="k", lw=0.7, label="0 dB" if db else "|L| = 1")
    px, py = _broken(x, _phase_360(loop))
    ax_phase.semilogx(px, py, lw=0.9, color="C0", gid="loop_phase")
    ax_phase.axhline(-180.0, color="k", lw=0.7, label="-180 deg")
    critical = critical_crossover(analysis)
    if analysis.gain_crossovers:
        cw = _x([c.omega_rad_s for c in analysis.gain_crossovers], hz)
        ax_mag.plot(cw, np.full(cw.size, unity), "o", ms=4, mfc="none", color="C3",
                    label=f"gain crossovers ({cw.size})", gid="gain_crossovers")
        ax_phase.plot(cw, _phase_360(np.array([_crossover_value(c) for c in analysis.gain_crossovers])),
                      "o", ms=4, mfc="none", color="C3", gid="gain_crossover_phases")
    if critical is not None:
        cx = float(_x(critical.omega_rad_s, hz))
        ax_mag.plot([cx], [unity], "*", ms=12, color="red", label="critical crossover (sets PM)",
                    gid="critical_crossover")
        phase = float(_phase_360(_crossover_value(critical)))
        ax_phase.plot([cx], [phase], "*", ms=12, color="red", gid="critical_crossover_phase")
        ax_phase.annotate("", (cx, -180.0), xytext=(cx, phase),
                          arrowprops=dict(arrowstyle="<->", color="red", lw=0.8))
        ax_phase.annotate(f"PM {critical.margin:.3g} deg\nat {cx:.4g} {'Hz' if hz else 'rad/s'}",
                          (cx, (phase - 180.0) / 2), xytext=(6, 0), textcoords="offset points",
                          fontsize=7, color="red", va="center")
    if analysis.phase_crossovers:
        qx = _x([c.omega_rad_s for c in analysis.phase_crossovers], hz)
        gains = np.array([c.gain for c in analysis.phase_crossovers])
        ax_mag.plot(qx, _db(gains) if db else gains, "s", ms=4, mfc="none", color="C2",
                    label=f"phase crossovers ({qx.size})", gid="phase_crossovers")
        ax_phase.plot(qx, np.full(qx.size, -180.0), "s", ms=4, mfc="none", color="C2")
    ax_mag.text(0.99, 0.97, _margin_text(analysis), transform=ax_mag.transAxes, ha="right", va="top",
                fontsize=7, bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9), gid="margins")
    # modal frequencies, labels merged where modes nearly coincide and staggered where close on the axis
    margins = {m.n: m.omega_rad_s for m in analysis.modal_margins}
    numbers = sorted(margins) if modes is None else [int(n) for n in modes if int(n) in margins]
    lo, hi = x[0], x[-1]
    inside = [n for n in numbers if lo <= _x(margins[n], hz) <= hi]
    if inside:
        labels = mode_labels([_x(margins[n], hz) for n in inside], inside)
        decades = np.log10(hi / lo) if hi > lo else 1.0
        rows = _label_rows([np.log10(f) for f, _, _ in labels], gap=0.08 * decades)
        for (f, text, members), row in zip(labels, rows):
            for n in members:
                ax_mag.axvline(_x(margins[n], hz), color="0.8", lw=0.5, zorder=0)
                ax_phase.axvline(_x(margins[n], hz), color="0.8", lw=0.5, zorder=0)
            if row is None:        # no free row near it: its line stays, its label would cover another
                continue
            ax_mag.annotate(text, (f, 0.0), xycoords=("data", "axes fraction"), xytext=(0, 3 + 8 * row),
                            textcoords="offset points", fontsize=6, ha="center", va="bottom", rotation=0,
                            gid="mode_label")
    ax_mag.set_ylabel(ylabel)
    ax_phase.set_ylabel("phase of L (deg, wrapped to [-360, 0))")
    ax_phase.set_ylim(-370, 10)
    ax_phase.set_yticks(np.arange(-360, 1, 90))
    ax_phase.set_xlabel(_frequency_label(hz))
    for ax in (ax_mag, ax_phase):
        ax.grid(True, which="both", lw=0.3)
    ax_mag.legend(fontsize=7, loc="lower left")
    _suptitle(fig, title or "loop L = K P: crossovers and margins")
    return _save(fig, path)


def plot_sensitivity(analysis, path, title=None, hz=False):
    """|S| = |1 / (1 + L)| and |T| = |L / (1 + L)| in dB on the analysis grid, their peaks marked.

    Parameters
    ----------
    analysis : statespace.loop_analysis.LoopAnalysis
    path : str or Path
    title : str, optional
    hz : bool
        Frequency axis in Hz instead of rad/s.

    Returns
    -------
    Path
        `path`.
    """
    _check_analysis(analysis)
    plt = _pyplot()
    w, loop = _curve(analysis)
    x = _x(w, hz)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    with np.errstate(divide="ignore", invalid="ignore"):
        s, t = 1 / (1 + loop), loop / (1 + loop)
    ax.semilogx(x, _db(s), lw=0.9, color="C0", label="|S| = |1/(1 + L)|", gid="sensitivity")
    ax.semilogx(x, _db(t), lw=0.9, color="C1", label="|T| = |L/(1 + L)|", gid="complementary")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axhline(20 * np.log10(2.0), color="0.5", lw=0.6, ls="--", label="|S| = 2 (6 dB)")
    unit = "Hz" if hz else "rad/s"
    peaks = [("|S|", analysis.sensitivity_peak, analysis.sensitivity_peak_omega, "C0", "sensitivity_peak"),
             ("|T|", analysis.complementary_sensitivity_peak, analysis.complementary_sensitivity_peak_omega,
              "C1", "complementary_peak")]
    lines = []
    for name, peak, where, color, gid in peaks:
        if np.isfinite(peak) and np.isfinite(where):
            px = float(_x(where, hz))
            ax.plot([px], [20 * np.log10(peak)], "v", ms=7, color=color, gid=gid)
            lines.append(f"peak {name} {peak:.3g} ({20 * np.log10(peak):.2g} dB) at {px:.4g} {unit}")
    ax.text(0.99, 0.03, "\n".join(lines), transform=ax.transAxes, ha="right", va="bottom", fontsize=7,
            bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9))
    finite = np.concatenate([_db(s), _db(t)])
    finite = finite[np.isfinite(finite)]
    if finite.size:
        ax.set_ylim(max(finite.min(), -80.0) - 3, min(finite.max(), 80.0) + 6)
    ax.set_xlabel(_frequency_label(hz))
    ax.set_ylabel("magnitude (dB)")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, loc="upper left")
    _suptitle(fig, title or "sensitivity |S| and complementary sensitivity |T|")
    return _save(fig, path)


def plot_nichols(analysis, path, title=None, gain_limits=(-80.0, 80.0)):
    """Nichols chart of L: phase (deg, wrapped to [-360, 0)) against gain (dB), on the analysis grid.

    python-control's `nichols_plot` picks its own frequency grid, which
    misses the peaks of lightly damped modes; this draws ``analysis.loop``
    on the modal grid with every refined crossover inserted.

    Parameters
    ----------
    analysis : statespace.loop_analysis.LoopAnalysis
    path : str or Path
    title : str, optional
    gain_limits : (float, float)
        dB range shown (the low-frequency rigid-body gain runs far above).

    Returns
    -------
    Path
        `path`.
    """
    _check_analysis(analysis)
    plt = _pyplot()
    w, loop = _curve(analysis)
    fig, ax = plt.subplots(figsize=(7, 6))
    # a phase wrap is a jump in x: the curve is broken there
    cut = np.flatnonzero(np.abs(np.diff(_phase_360(loop))) > 180.0) + 1
    px, py = np.insert(_phase_360(loop), cut, np.nan), np.insert(_db(loop), cut, np.nan)
    ax.plot(px, py, lw=0.8, color="C0", label="L = K P (modal grid)", gid="loop")
    ax.plot([-180.0], [0.0], "r+", ms=14, mew=2, label="critical point (-180 deg, 0 dB)", gid="critical_point")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.axvline(-180.0, color="k", lw=0.5)
    critical = critical_crossover(analysis)
    if analysis.gain_crossovers:
        values = np.array([_crossover_value(c) for c in analysis.gain_crossovers])
        ax.plot(_phase_360(values), _db(values), "o", ms=5, mfc="none", color="C3",
                label=f"gain crossovers ({values.size})", gid="gain_crossovers")
    if critical is not None:
        value = _crossover_value(critical)
        ax.plot(_phase_360(value), _db(value), "*", ms=12, color="red",
                label=f"critical: PM {critical.margin:.3g} deg at {critical.omega_rad_s:.4g} rad/s",
                gid="critical_crossover")
    if analysis.phase_crossovers:
        values = np.array([_crossover_value(c) for c in analysis.phase_crossovers])
        ax.plot(_phase_360(values), _db(values), "s", ms=5, mfc="none", color="C2",
                label=f"phase crossovers ({values.size})", gid="phase_crossovers")
    # arrows of increasing frequency, at a few points inside the view
    _arrows(ax, _phase_360(loop), _db(loop), (-360, 0), gain_limits)
    ax.text(0.01, 0.99, _margin_text(analysis), transform=ax.transAxes, ha="left", va="top", fontsize=7,
            bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9))
    ax.set_xlim(-370, 10)
    ax.set_xticks(np.arange(-360, 1, 45))
    ax.set_ylim(*gain_limits)
    ax.set_xlabel("phase of L (deg, wrapped to [-360, 0))")
    ax.set_ylabel("|L| (dB)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="lower left")
    _suptitle(fig, title or "Nichols chart of L (arrows: increasing frequency)")
    return _save(fig, path)


def _arrows(ax, x, y, xlim, ylim, count=8):
    """Arrows along (x, y) in the direction of increasing index (frequency), inside the limits."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    inside = np.flatnonzero((x[:-1] > xlim[0]) & (x[:-1] < xlim[1]) & (y[:-1] > ylim[0]) & (y[:-1] < ylim[1])
                            & (np.abs(np.diff(x)) < 0.25 * (xlim[1] - xlim[0]))
                            & (np.abs(np.diff(y)) < 0.25 * (ylim[1] - ylim[0])))
    if not inside.size:
        return
    for k in inside[np.linspace(0, inside.size - 1, min(count, inside.size)).astype(int)]:
        if x[k + 1] == x[k] and y[k + 1] == y[k]:
            continue
        ax.annotate("", (x[k + 1], y[k + 1]), xytext=(x[k], y[k]),
                    arrowprops=dict(arrowstyle="-|>", color="C0", lw=0.8, mutation_scale=10))


def plot_nyquist(analysis, path, title=None, clip=3.0):
    """Nyquist plot of L near the critical point -1, |L| clipped at `clip`.

    Points with |L| > `clip` are drawn at radius `clip` with their phase
    (a radial clipping outside the unit circle: it neither moves a point
    across the unit circle nor changes how often the curve encircles -1),
    so the region around -1, where the margins live, stays readable.

    Parameters
    ----------
    analysis : statespace.loop_analysis.LoopAnalysis
    path : str or Path
    title : str, optional
    clip : float
        Radius (> 1) at which |L| is clipped.

    Returns
    -------
    Path
        `path`.
    """
    _check_analysis(analysis)
    if not clip > 1:
        raise ValueError(f"clip must be > 1 (the unit circle stays unclipped), got {clip!r}")
    plt = _pyplot()
    w, loop = _curve(analysis)
    radius = np.abs(loop)
    shown = np.where(radius > clip, loop * (clip / np.where(radius > 0, radius, 1.0)), loop)
    fig, ax = plt.subplots(figsize=(7, 7))
    theta = np.linspace(0, 2 * np.pi, 721)
    ax.plot(np.cos(theta), np.sin(theta), color="0.5", lw=0.7, ls="--", label="unit circle |L| = 1")
    ax.plot(clip * np.cos(theta), clip * np.sin(theta), color="0.85", lw=0.7, label=f"clip radius {clip:g}")
    ax.plot(shown.real, -shown.imag, color="C0", lw=0.5, alpha=0.2, label="L(-j w) (mirror)")
    ax.plot(shown.real, shown.imag, color="C0", lw=0.9, label="L(j w), w > 0", gid="loop")
    ax.plot([-1.0], [0.0], "r+", ms=14, mew=2, label="critical point -1", gid="critical_point")
    critical = critical_crossover(analysis)
    if analysis.gain_crossovers:
        values = np.array([_crossover_value(c) for c in analysis.gain_crossovers])
        ax.plot(values.real, values.imag, "o", ms=5, mfc="none", color="C3",
                label=f"gain crossovers ({values.size})", gid="gain_crossovers")
    if critical is not None:
        value = _crossover_value(critical)
        ax.plot([value.real], [value.imag], "*", ms=12, color="red",
                label=f"critical: PM {critical.margin:.3g} deg at {critical.omega_rad_s:.4g} rad/s",
                gid="critical_crossover")
    if analysis.phase_crossovers:
        values = np.array([_crossover_value(c) for c in analysis.phase_crossovers])
        values = np.where(np.abs(values) > clip, values * clip / np.abs(values), values)
        ax.plot(values.real, values.imag, "s", ms=5, mfc="none", color="C2",
                label=f"phase crossovers ({values.size})", gid="phase_crossovers")
    _arrows(ax, shown.real, shown.imag, (-clip * 1.05, clip * 1.05), (-clip * 1.05, clip * 1.05))
    ax.text(0.01, 0.99, _margin_text(analysis), transform=ax.transAxes, ha="left", va="top", fontsize=7,
            bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9))
    ax.set_xlim(-clip * 1.1, clip * 1.1)
    ax.set_ylim(-clip * 1.1, clip * 1.1)
    ax.set_aspect("equal")
    ax.set_xlabel("Re L (-)")
    ax.set_ylabel("Im L (-)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="lower right")
    _suptitle(fig, title or f"Nyquist plot of L near -1, |L| clipped at {clip:g} (arrows: increasing frequency)")
    return _save(fig, path)


def plot_pole_zero(system, path, title=None, output=None, input=None):
    """Poles and zeros of one pair of a modal plant (or of a closed loop), in rad/s.

    The imaginary axis (upper half-plane; conjugates implied) is log scaled
    and the real axis symmetric-log scaled, so lightly damped poles a
    fraction of a percent left of the imaginary axis, over decades of
    frequency, stay readable.  Poles and zeros from `pole_zero` (no
    polynomial roots of a high-order transfer function).  Poles and zeros at
    the origin or on the real axis are counted in the legend.

    Parameters
    ----------
    system : control.StateSpace
        A SISO pair ``plant[o, i]`` of `statespace.plant`, a plant with
        `output` and `input`, or a closed loop.
    path : str or Path
    title : str, optional
    output, input : str, optional

    Returns
    -------
    Path
        `path`.
    """
    poles, zeros = pole_zero(system, output, input)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 6))
    complex_ = lambda p: p[p.imag > 0]       # noqa: E731
    real = lambda p: p[p.imag <= 0]           # noqa: E731
    cp, cz = complex_(poles), complex_(zeros)
    ax.plot(cp.real, cp.imag, "x", ms=7, color="C3", label=f"poles ({cp.size} complex pairs)", gid="poles")
    ax.plot(cz.real, cz.imag, "o", ms=6, mfc="none", color="C0",
            label=f"zeros ({cz.size} pairs: undamped anti-resonances j w_z)", gid="zeros")
    notes = []
    for name, values in (("poles", real(poles)), ("zeros", real(zeros))):
        at_origin = int(np.count_nonzero(np.abs(values) == 0))
        if at_origin:
            notes.append(f"{at_origin} {name} at s = 0 (rigid body)" if name == "poles"
                         else f"{at_origin} zeros at s = 0")
        others = values[np.abs(values) > 0]
        if others.size:
            notes.append(f"{others.size} real {name}: " + ", ".join(f"{v.real:.3g}" for v in others[:6])
                         + (" ..." if others.size > 6 else ""))
    finite = np.concatenate([cp.imag, cz.imag])
    if finite.size:
        ax.set_yscale("log")
        ax.set_ylim(finite.min() / 2, finite.max() * 2)
        reals = np.abs(np.concatenate([cp.real, cz.real]))
        reals = reals[reals > 0]
        threshold = reals.min() if reals.size else 1e-6 * finite.min()
        ax.set_xscale("symlog", linthresh=threshold)
        span = (reals.max() if reals.size else threshold) * 3
        ax.set_xlim(-span, threshold)         # the left half-plane and the imaginary axis
        decades = np.arange(np.ceil(np.log10(threshold)), np.floor(np.log10(span)) + 1)
        ax.set_xticks([0.0, *(-(10.0**decades))])
    ax.axvline(0.0, color="k", lw=0.6)
    if notes:
        ax.text(0.01, 0.01, "\n".join(notes), transform=ax.transAxes, ha="left", va="bottom", fontsize=7,
                bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9))
    ax.set_xlabel("real part (rad/s, symmetric log)")
    ax.set_ylabel("imaginary part (rad/s, log; upper half-plane)")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, loc="upper left")
    _suptitle(fig, title or "poles and zeros")
    return _save(fig, path)
