"""Figures of single results: a trajectory's phase diagram, a periodic orbit, the convergence of the
Lyapunov exponents and the amplitude spectrum of the response."""

from __future__ import annotations

from .style import COLORS, LABEL_U, LABEL_V, figure, param_text, savefig


def plot_trajectory(tr, path, pdf: bool = False):
    """Phase diagram (u, u') of a :class:`~gearsym.numeric.engine.flow.Trajectory`, boundaries dashed."""
    fig, ax = figure(size=(5.6, 4.2))
    s = tr.samples
    if s.size:
        ax.plot(s[:, 1], s[:, 2], color=COLORS[0], lw=0.7, label="trajectory")
    ax.plot(tr.poincare[:, 0], tr.poincare[:, 1], "o", ms=3.5, color=COLORS[1], label="Poincaré points")
    for b in (-1, 1):
        ax.axvline(b, color="0.4", ls="--", lw=0.8)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    ax.set_title(f"{tr.motion}, {tr.mapping or 'no crossing'}\n{param_text(tr.params)}")
    ax.legend(loc="best")
    return savefig(fig, path, pdf=pdf)


def plot_orbit(orbit, samples, path, pdf: bool = False):
    """A periodic orbit: phase portrait (u, u') with its Poincaré points, and u(t) over n periods.

    ``samples`` are rows (t, u, u') of one traversal (``simulate(..., samples_per_period=...)``
    from the fixed point); the boundaries u = +-1 are dashed and the section times dotted.

    >>> # plot_orbit(find_periodic_orbit(GearParams(f_av=0.08)), tr.samples, "orbit.png")
    """
    import numpy as np

    fig, (ax, bx) = figure(1, 2, size=(9.6, 4.0), width_ratios=(1, 1.25))
    s = np.asarray(samples)
    n = orbit.period
    T = orbit.params.period
    t0 = s[0, 0] if s.size else 0.0
    ax.plot(s[:, 1], s[:, 2], color=COLORS[0], lw=0.9)
    pts = [orbit.fixed_point]
    for k in range(1, n):
        i = int(np.argmin(np.abs(s[:, 0] - (t0 + k * T))))
        pts.append(s[i, 1:3])
    pts = np.asarray(pts)
    ax.plot(pts[:, 0], pts[:, 1], "o", ms=5, color=COLORS[1], mec="k", label="Poincaré points")
    bx.plot((s[:, 0] - t0) / T, s[:, 1], color=COLORS[0], lw=0.9)
    for b in (-1, 1):
        ax.axvline(b, color="0.4", ls="--", lw=0.8)
        bx.axhline(b, color="0.4", ls="--", lw=0.8)
    for k in range(n + 1):
        bx.axvline(k, color="0.6", ls=":", lw=0.7)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    ax.legend(loc="best")
    bx.set_xlabel(r"$t / T$ (forcing periods from the section)")
    bx.set_ylabel(LABEL_U)
    n_min = orbit.minimal_period or n
    per = f"period {n}" + (f" (minimal period {n_min})" if n_min < n else "")
    stab = "stable" if orbit.stable else "unstable"
    mu = ", ".join(f"{abs(m):.4f}" for m in orbit.multipliers)
    fig.suptitle(f"{per} orbit, {orbit.motion}, {orbit.mapping or 'no crossing'}; {stab}, "
                 f"$|\\mu|$ = {mu}\n{param_text(orbit.params)}", fontsize=10)
    return savefig(fig, path, pdf=pdf)


def plot_lyapunov(result, path, pdf: bool = False):
    """Convergence of the Lyapunov exponents: running estimates lambda_1, lambda_2 against time.

    The upper panel shows both estimates with their final values dotted; the lower one the
    deviation of their sum from -2 xi (the exact trace of the linearisation), which stays at
    rounding level.

    >>> # plot_lyapunov(lyapunov_spectrum(GearParams(f_av=0.058)), "lyap.png")
    """
    import numpy as np

    fig, (ax, bx) = figure(2, 1, size=(6.4, 5.2), sharex=True, height_ratios=(2.2, 1))
    t = np.asarray(result.times) / result.params.period
    h = np.asarray(result.history)
    for i, lab in enumerate((r"$\lambda_1$", r"$\lambda_2$")):
        ax.plot(t, h[:, i], color=COLORS[i], lw=0.9, label=f"{lab} = {result.exponents[i]:+.5f}")
        ax.axhline(result.exponents[i], color=COLORS[i], ls=":", lw=0.7)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_ylabel("running estimate (per unit time)")
    ax.legend(loc="best")
    bx.plot(t, h.sum(axis=1) + 2 * result.params.xi, color=COLORS[2], lw=0.9)
    bx.axhline(0.0, color="k", lw=0.6)
    bx.ticklabel_format(axis="y", style="sci", scilimits=(0, 0), useOffset=False)
    bx.set_ylabel(r"$\lambda_1 + \lambda_2 + 2\xi$")
    bx.set_xlabel("forcing periods averaged")
    ax.set_title(f"Lyapunov exponents ({result.status}, spread {result.spread:.1e})\n"
                 f"{param_text(result.params)}")
    return savefig(fig, path, pdf=pdf)


def plot_spectrum(spec, path, pdf: bool = False, max_frequency: float = 4.0):
    """Amplitude spectrum of u (log scale) against frequency in units of omega, sub-harmonics marked.

    Harmonics k omega are grey dotted lines; the sub-harmonics m omega / n of a detected period n
    are labelled; the mean (frequency 0) is given in the legend rather than drawn.

    >>> # plot_spectrum(response_spectrum(GearParams(f_av=0.064)), "spectrum.png")
    """
    import numpy as np

    from fractions import Fraction

    fig, ax = figure(size=(6.8, 4.2))
    f = np.asarray(spec.frequency)
    a = np.asarray(spec.amplitude)
    sel = (f > 0) & (f <= max_frequency)
    top = float(a[sel].max())
    floor = top * 1e-6  # six decades: lines below are numerical noise of the sampled response
    show = sel & (a > floor)
    ax.vlines(f[show], floor, a[show], color=COLORS[0], lw=1.2,
              label=f"$|\\hat u|$ over {spec.periods} periods (mean {a[0]:.4f})")
    ax.set_yscale("log")
    ax.set_ylim(floor, top * 8)
    for k in range(1, int(max_frequency) + 1):
        ax.axvline(k, color="0.6", ls=":", lw=0.7)
    for i, fs in enumerate(spec.subharmonics):
        amp = max(spec.amplitude_at(fs), floor)
        ax.plot([fs], [amp * 2.2], "v", color=COLORS[1], ms=5, label="sub-harmonics $m\\omega/n$" if i == 0 else None)
        fr = Fraction(fs).limit_denominator(spec.period)
        if spec.period <= 8 and fs < 1:
            lab = (f"$\\omega/{fr.denominator}$" if fr.numerator == 1
                   else f"${fr.numerator}\\omega/{fr.denominator}$")
            ax.annotate(lab, (fs, amp * 2.2), textcoords="offset points", xytext=(0, 6), ha="center",
                        fontsize=8, color=COLORS[1])
    ax.set_xlim(0, max_frequency)
    ax.set_xticks(np.arange(0, max_frequency + 0.01, 0.5))
    ax.set_xlabel(r"frequency / $\omega$")
    ax.set_ylabel(r"amplitude of $u$")
    per = f"period {spec.period}" if spec.period else "no period (aperiodic)"
    ax.set_title(f"amplitude spectrum of $u$: {per}\n{param_text(spec.params)}")
    ax.legend(loc="upper right")
    return savefig(fig, path, pdf=pdf)
