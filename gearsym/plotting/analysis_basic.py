"""Figures of single results: a trajectory's phase diagram, a periodic orbit, the convergence of the
Lyapunov exponents and the amplitude spectrum of the response."""

from __future__ import annotations

from .style import COLORS, deflection_label, draw_u_boundaries, figure, fit_title, label, param_text, savefig


def plot_trajectory(tr, path, pdf: bool = False):
    """Phase diagram (u, u') of a :class:`~gearsym.numeric.engine.flow.Trajectory`, boundaries dashed.

    For an n-coordinate model: every element's deflection (:func:`plot_elements`)."""
    if tr.elements is not None:
        return plot_elements(tr.params, tr.samples, tr.poincare, path, tr.motion, pdf=pdf)
    fig, ax = figure(size=(5.6, 4.2))
    s = tr.samples
    if s.size:
        ax.plot(s[:, 1], s[:, 2], color=COLORS[0], lw=0.7, label="trajectory")
    ax.plot(tr.poincare[:, 0], tr.poincare[:, 1], "o", ms=3.5, color=COLORS[1], label="Poincaré points")
    draw_u_boundaries(tr.params, axes_vertical=(ax,))
    u = _coordinate(tr.params)
    ax.set_xlabel(label(u, tr.params))
    ax.set_ylabel(label(u + "'", tr.params))
    fit_title(fig, f"{tr.motion}, {tr.mapping or 'no crossing'}\n{param_text(tr.params)}", ax=ax)
    ax.legend(loc="best")
    return savefig(fig, path, pdf=pdf)


def plot_orbit(orbit, samples, path, pdf: bool = False):
    """A periodic orbit: phase portrait (u, u') with its Poincaré points, and u(t) over n periods.

    ``samples`` are rows (t, u, u') of one traversal (``simulate(..., samples_per_period=...)``
    from the fixed point); the model's contact boundaries (u = +-1 for the paper's) are dashed
    and the section times dotted.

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
    draw_u_boundaries(orbit.params, axes_vertical=(ax,), axes_horizontal=(bx,))
    for k in range(n + 1):
        bx.axvline(k, color="0.6", ls=":", lw=0.7)
    u = _coordinate(orbit.params)
    ax.set_xlabel(label(u, orbit.params))
    ax.set_ylabel(label(u + "'", orbit.params))
    ax.legend(loc="best")
    bx.set_xlabel(r"$t / T$ (forcing periods from the section)")
    bx.set_ylabel(label(u, orbit.params))
    per, stab_mu = _orbit_title(orbit)
    fit_title(fig, f"{per} orbit, {orbit.motion}, {orbit.mapping or 'no crossing'}; {stab_mu}\n"
                   f"{param_text(orbit.params)}", fontsize=10)
    return savefig(fig, path, pdf=pdf)


def plot_elements(model, samples, points, path, title: str, n_periods: int | None = None,
                  pdf: bool = False):
    """A motion of an n-coordinate model, seen by its clearance elements.

    For every element e the deflection delta_e = l_e . q: its phase portrait (delta_e, delta_e')
    with the Poincaré points (top row) and delta_e(t) (bottom row), the boundaries
    delta_e = b+ and delta_e = -b- dashed.  ``samples`` are rows (t, q_1..q_n, q_1'..q_n'),
    ``points`` Poincaré states (k, 2n); ``n_periods`` dots that many section times from the
    first sample.

    >>> # plot_elements(model, tr.samples, tr.poincare, "motion.png", tr.motion)
    """
    import numpy as np

    from ..codegen import compiled
    from ..model.convert import as_model

    model = as_model(model)
    n = model.structure.n
    names = [e.name for e in model.structure.elements]
    L, G = compiled(model).geometry(model)
    E = len(names)
    fig, axes = figure(2, E, size=(3.4 * E + 0.6, 6.4), squeeze=False)
    s = np.asarray(samples).reshape(-1, 1 + 2 * n)
    x = np.asarray(points, dtype=float).reshape(-1, 2 * n)
    T = model.period
    t0 = s[0, 0] if s.size else 0.0
    d, dv = s[:, 1:1 + n] @ L.T, s[:, 1 + n:] @ L.T
    pd, pv = x[:, :n] @ L.T, x[:, n:] @ L.T
    for e in range(E):
        ax, bx = axes[0, e], axes[1, e]
        ax.plot(d[:, e], dv[:, e], color=COLORS[0], lw=0.9)
        ax.plot(pd[:, e], pv[:, e], "o", ms=5, color=COLORS[1], mec="k",
                label="Poincaré points" if e == 0 else None)
        bx.plot((s[:, 0] - t0) / T, d[:, e], color=COLORS[0], lw=0.9)
        for b, side in ((G[e, 0], "drive"), (-G[e, 1], "back")):
            ax.axvline(b, color="0.4", ls="--", lw=0.8, gid=f"boundary: {names[e]} {side} side")
            bx.axhline(b, color="0.4", ls="--", lw=0.8, gid=f"boundary: {names[e]} {side} side")
        for k in range((n_periods or 0) + 1 if n_periods else 0):
            bx.axvline(k, color="0.6", ls=":", lw=0.7)
        ax.set_title(names[e])
        ax.set_xlabel(deflection_label(names[e]))
        ax.set_ylabel(deflection_label(names[e], dot=True))
        bx.set_xlabel(r"$t / T$")
        bx.set_ylabel(deflection_label(names[e]))
    axes[0, 0].legend(loc="best")
    fit_title(fig, f"{title}\n{param_text(model)}", fontsize=10)
    return savefig(fig, path, pdf=pdf)


def _coordinate(params) -> str:
    """The name of a one-coordinate model's coordinate (``u`` for the paper's)."""
    from ..model.convert import as_model

    return as_model(params).structure.coordinates[0]


def _wrapped(text: str, width: int) -> str:
    """A ", "-separated parameter line broken into lines of at most ``width`` characters
    (mathtext source characters, a rough measure of the printed width)."""
    lines, cur = [], ""
    for part in text.split(", "):
        if cur and len(cur) + 2 + len(part) > width:
            lines.append(cur + ",")
            cur = part
        else:
            cur = f"{cur}, {part}" if cur else part
    return "\n".join(lines + [cur])


def plot_orbit_elements(orbit, samples, path, pdf: bool = False):
    """A periodic orbit of an n-coordinate model per element (:func:`plot_elements`).

    ``samples`` are rows (t, q, q') of one traversal from the fixed point
    (``simulate(..., samples_per_period=...)``); its Poincaré points are the fixed point and
    the samples nearest the later section times.

    >>> # plot_orbit_elements(find_periodic_orbit(bearing_model()), tr.samples, "orbit.png")
    """
    import numpy as np

    s = np.asarray(samples)
    T = orbit.params.period
    idx = [int(np.argmin(np.abs(s[:, 0] - (s[0, 0] + k * T)))) for k in range(1, orbit.period)]
    pts = np.vstack([np.asarray(orbit.fixed_point, dtype=float)] + [s[i, 1:] for i in idx])
    per, stab_mu = _orbit_title(orbit)
    return plot_elements(orbit.params, s, pts, path, f"{per} orbit, {orbit.motion}; {stab_mu}",
                         n_periods=orbit.period, pdf=pdf)


def _orbit_title(orbit) -> tuple[str, str]:
    """("period n (minimal period m)", "stable, |mu| = ...") of a periodic orbit's figure title."""
    n = orbit.period
    n_min = orbit.minimal_period or n
    per = f"period {n}" + (f" (minimal period {n_min})" if n_min < n else "")
    mu = ", ".join(f"{abs(m):.4f}" for m in orbit.multipliers)
    return per, f"{'stable' if orbit.stable else 'unstable'}, $|\\mu|$ = {mu}"


def plot_lyapunov(result, path, pdf: bool = False):
    """Convergence of the Lyapunov exponents: running estimates of all 2n against time.

    The upper panel shows every estimate with its final value dotted.  The lower one is the
    running sum minus the derived Liouville rate: where tr A is one constant (the paper's model:
    -2 xi) it stays at rounding level; otherwise (contact damping: the rate depends on the time
    spent in contact) the reference is the derived mean rate over the whole run
    (:attr:`LyapunovResult.expected_sum`), which the running sum reaches at the end.

    >>> # plot_lyapunov(lyapunov_spectrum(GearParams(f_av=0.058)), "lyap.png")
    """
    import numpy as np

    from ..numeric.maps.lyapunov import constant_rate

    fig, (ax, bx) = figure(2, 1, size=(6.4, 5.6), sharex=True, height_ratios=(2.2, 1))
    t = np.asarray(result.times) / result.params.period
    h = np.asarray(result.history)
    for i in range(h.shape[1]):
        c = COLORS[i % len(COLORS)]
        ax.plot(t, h[:, i], color=c, lw=0.9, label=f"$\\lambda_{{{i + 1}}}$ = {result.exponents[i]:+.5f}")
        ax.axhline(result.exponents[i], color=c, ls=":", lw=0.7)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_ylabel("running estimate (per unit time)")
    ax.legend(loc="best", ncol=1 if h.shape[1] <= 2 else 2, fontsize=8)
    rate = constant_rate(result.params)
    ref = rate if rate is not None else result.expected_sum
    bx.plot(t, h.sum(axis=1) - ref, color=COLORS[2], lw=0.9)
    bx.axhline(0.0, color="k", lw=0.6)
    bx.ticklabel_format(axis="y", style="sci", scilimits=(0, 0), useOffset=False)
    bx.set_ylabel(f"$\\sum\\lambda_i - ({ref:.6g})$")
    if rate is None:
        bx.set_title("against the derived mean rate over the whole run (tr A varies with contact)",
                     fontsize=8)
    bx.set_xlabel("forcing periods averaged")
    ax.set_title(f"Lyapunov exponents ({result.status}, spread {result.spread:.1e})\n"
                 f"{_wrapped(param_text(result.params), 96)}", fontsize=10)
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
    u = label(_coordinate(spec.params), spec.params)
    ax.set_xlabel(r"frequency / $\omega$")
    ax.set_ylabel(f"amplitude of {u}")
    per = f"period {spec.period}" if spec.period else "no period (aperiodic)"
    fit_title(fig, f"amplitude spectrum of {u}: {per}\n{param_text(spec.params)}", ax=ax)
    ax.legend(loc="upper right")
    return savefig(fig, path, pdf=pdf)
