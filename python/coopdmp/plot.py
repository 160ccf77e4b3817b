"""Figures of the reproduced experiments (matplotlib, Agg backend, PNG).

Each ``figN(result, path)`` draws an :class:`coopdmp.experiments.ExperimentResult` of the
matching experiment, in the paper's arrangement where it has one (with and without cooperation
side by side), with labelled axes and units, legends, and the disturbance windows shaded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coopdmp._extras import require

matplotlib = require("matplotlib", "plot", "coopdmp.plot")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: Colours of manipulator 1 and 2.
ARM = ("C0", "C3")
PUSH = dict(color="C1", alpha=0.18, lw=0)
HOLD = dict(color="C3", alpha=0.15, lw=0)
OFF = dict(color="0.5", alpha=0.15, lw=0)
DPI = 90


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _robot(result) -> str:
    """What carried the grips, for a figure's title (nothing for the default point masses)."""
    robot = result.params.get("robot", "point")
    return "" if robot == "point" else "\nrobot: two 7-DoF LWR-like arms (Cartesian impedance)"


def _every(n: int, target: int = 1500) -> slice:
    """A slice thinning n samples to about ``target`` for drawing."""
    return slice(None, None, max(1, n // target))


def fig2(result, path: str | Path) -> Path:
    """Equilibria: two-agent rollouts on and beside the goal line, their distance to the goals
    over time, and a three-agent undesired equilibrium with its balancing vectors."""
    two, p = result.runs["two"], result.params
    g, closed = two["goals"], two["closed_form"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    ax = axes[0]
    for key, style, label in (
        ("swapped", "-", "start on the goal line"),
        ("off_line", ":", f"start {p['off_line']:g} m beside it"),
    ):
        x = two[key].x[_every(len(two[key].x))]
        for i in range(2):
            ax.plot(
                x[:, i, 0], x[:, i, 1], style, color=ARM[i], lw=1.8, label=f"$x_{i + 1}$, {label}"
            )
            ax.plot(*x[0, i], "o", color=ARM[i], mfc="white")
    ax.plot(g[:, 0], g[:, 1], "k*", ms=14, label="goals $g_1, g_2$ (desired equilibrium)")
    ax.plot(
        closed[:, 0],
        closed[:, 1],
        "X",
        color="C2",
        ms=11,
        label="undesired equilibrium (closed form)",
    )
    for i, name in enumerate(("$g_1$", "$g_2$")):
        ax.annotate(name, g[i], textcoords="offset points", xytext=(-6, 10))
    ax.set(xlabel="x (m)", ylabel="y (m)", title="2 agents: paths (open circles: starts)")
    ax.set_ylim(-0.45, 0.35)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)

    ax = axes[1]
    for key, style in (("swapped", "-"), ("off_line", ":")):
        r = two[key]
        for i in range(2):
            ax.semilogy(
                r.t,
                np.linalg.norm(r.x[:, i] - g[i], axis=1) + 1e-16,
                style,
                color=ARM[i],
                label=f"$|x_{i + 1} - g_{i + 1}|$, {key.replace('_', ' ')}",
            )
    ax.set(
        xlabel="time (s)",
        ylabel="distance to own goal (m)",
        ylim=(1e-6, 5),
        title="on the line: stuck; beside it: at the goals",
    )
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")

    ax = axes[2]
    three = result.runs.get("three")
    if three is not None:
        g3, x3 = three["goals"], three["equilibrium"]
        closed_g = np.vstack([g3, g3[:1]])
        closed_x = np.vstack([x3, x3[:1]])
        ax.plot(closed_g[:, 0], closed_g[:, 1], "k--", lw=1, label="goal formation")
        ax.plot(g3[:, 0], g3[:, 1], "k*", ms=12, label="goals")
        ax.plot(
            closed_x[:, 0],
            closed_x[:, 1],
            "-",
            color="C2",
            lw=1.5,
            label=f"undesired equilibrium ({three['stability']})",
        )
        ax.plot(x3[:, 0], x3[:, 1], "X", color="C2", ms=10)
        scale = 0.35  # arrows at 35 % of their length, so both stay inside the plot
        ax.quiver(
            x3[:, 0],
            x3[:, 1],
            three["attraction"][:, 0] * scale,
            three["attraction"][:, 1] * scale,
            angles="xy",
            scale_units="xy",
            scale=1,
            color="C0",
            width=0.007,
            label=r"goal attraction $\beta (g - x^*)$ (x 0.35)",
        )
        ax.quiver(
            x3[:, 0],
            x3[:, 1],
            three["cooperation"][:, 0] * scale,
            three["cooperation"][:, 1] * scale,
            angles="xy",
            scale_units="xy",
            scale=1,
            color="C3",
            width=0.007,
            label=r"cooperation $\kappa\, c(x^*)$ (x 0.35)",
        )
        xr = three["rollout"].x[_every(len(three["rollout"].x))]
        for i in range(3):
            ax.plot(
                xr[:, i, 0],
                xr[:, i, 1],
                ":",
                color="0.55",
                lw=0.9,
                label=f"rollout from {p['nudge'] * 100:g} cm beside it" if i == 0 else None,
            )
        for i in range(3):
            ax.annotate(f"$g_{i + 1}$", g3[i], textcoords="offset points", xytext=(5, 5))
            ax.annotate(f"$x_{i + 1}^*$", x3[i], textcoords="offset points", xytext=(5, -12))
    ax.set(xlabel="x (m)", ylabel="y (m)", title="3 agents: undesired equilibrium (eq 20)")
    ax.set_xlim(-0.45, 1.45)
    ax.set_ylim(-0.35, 1.7)
    ax.set_aspect("equal", adjustable="box")
    ax.legend(fontsize=7, loc="upper center", ncol=2)
    ax.grid(alpha=0.3)
    fig.suptitle(r"Fig. 2 - equilibria of the cooperative DMPs ($\beta = \kappa = \delta = 1$)")
    fig.tight_layout()
    return _save(fig, path)


def fig4(result, path: str | Path) -> Path:
    """Push: the 2-D paths without and with cooperation side by side, formation error below."""
    p = result.params
    t0, t1 = p["push_t0"], p["push_t1"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.2), gridspec_kw=dict(height_ratios=(3, 2)))
    for col, key, title in (
        (0, "off", "without cooperation (kappa = eta = 0)"),
        (1, "on", f"with cooperation (kappa = eta = {p['kappa']:g})"),
    ):
        rec, quiet = result.runs[key], result.runs[key + "_quiet"]
        ax = axes[0, col]
        t = rec.t
        sl = _every(len(t))
        for i in range(2):
            ax.plot(
                quiet.x[sl, i, 0],
                quiet.x[sl, i, 1],
                "--",
                color="0.6",
                lw=1,
                label="undisturbed run" if i == 0 else None,
            )
            ax.plot(
                rec.x[sl, i, 0],
                rec.x[sl, i, 1],
                color=ARM[i],
                lw=1.6,
                label=f"manipulator {i + 1} (measured)",
            )
            during = (t >= t0) & (t < t1 + 1.0)
            ax.plot(
                rec.x[during, i, 0],
                rec.x[during, i, 1],
                color="C1",
                lw=3.5,
                alpha=0.6,
                label="push and 1 s after" if i == 0 else None,
            )
        for when in np.linspace(0, p["demo_duration"], 5):
            k = min(np.searchsorted(t, when), len(t) - 1)
            ax.plot(
                rec.x[k, :, 0],
                rec.x[k, :, 1],
                "-",
                color="0.25",
                lw=1,
                alpha=0.6,
                label="formation every 2 s" if when == 0 else None,
            )
        k = np.searchsorted(t, 0.5 * (t0 + t1))
        agent = int(p["push_agent"])
        f = np.array(p["push_force"]) / np.linalg.norm(p["push_force"]) * 0.08
        ax.annotate(
            "",
            xy=rec.x[k, agent, :2] + f,
            xytext=rec.x[k, agent, :2],
            arrowprops=dict(arrowstyle="->", color="C1", lw=2.5),
        )
        ax.annotate(
            f"push {np.linalg.norm(p['push_force']):g} N",
            rec.x[k, agent, :2] + f,
            color="C1",
            textcoords="offset points",
            xytext=(4, 0),
        )
        ax.set(xlabel="x (m)", ylabel="y (m)", title=title)
        ax.axis("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")

        ax = axes[1, col]
        ax.axvspan(t0, t1, **PUSH, label="push on manipulator 2")
        ax.plot(t, rec.formation_error * 1e3, "k", lw=1.4, label=r"$|x_1 - x_2| - d_{12}$")
        if key == "on":
            ax.plot(
                t, rec.formation_error * 1e5, color="C2", lw=1.0, label=r"the same $\times$ 100"
            )
        tol = p["settle_fraction"] * p["length"] * 1e3
        ax.axhline(tol, color="0.5", ls=":", lw=1, label=f"{p['settle_fraction']:.0%} of d12")
        ax.axhline(-tol, color="0.5", ls=":", lw=1)
        m = result.metrics[key]
        ax.set(
            xlabel="time (s)",
            ylabel="formation error (mm)",
            title=f"peak error {m['max_error_during_push_m'] * 1e3:.2f} mm; manipulator 1 "
            f"moved {m['other_manipulator_response_m'] * 1e3:.1f} mm",
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    lim = max(abs(np.array(axes[1, 0].get_ylim())).max(), 1.0)
    for ax in axes[1]:
        ax.set_ylim(-0.3 * lim, lim)
    fig.suptitle(
        "Fig. 4 - a push on manipulator 2 mid-motion, no beam; DMP coupling from measured positions"
        + _robot(result)
    )
    fig.tight_layout()
    return _save(fig, path)


def _shade_fig5(ax, p, labels=False):
    ax.axvspan(p["coop_off_t"], p["coop_on_t"], **OFF, label="cooperation off" if labels else None)
    ax.axvspan(p["hold_t0"], p["hold_t1"], **HOLD, label="manipulator 1 held" if labels else None)


def fig5(result, path: str | Path) -> Path:
    """Synchronisation: positions over time with the sync extension and with the paper's
    equations only, and the phase difference of both."""
    p = result.params
    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    centres = (0.0, p["distance"])
    for ax, key, title in (
        (
            axes[0],
            "sync",
            f"cooperation with coopdmp's phase-sync extension (rho = {p['sync']:g} rad/(m^2 s))",
        ),
        (axes[1], "paper", "paper's equations only (rho = 0)"),
    ):
        rec = result.runs[key]
        _shade_fig5(ax, p, labels=True)
        for i in range(2):
            ax.plot(
                rec.t,
                (rec.x[:, i, 0] - centres[i]) * 100,
                color=ARM[i],
                lw=1.4,
                label=f"manipulator {i + 1}",
            )
        ax.set(ylabel="position - centre (cm)", title=title, ylim=(-26, 19))
        ax.legend(fontsize=7, loc="upper left", ncol=4)
        ax.grid(alpha=0.3)
    ax = axes[2]
    _shade_fig5(ax, p)
    diffs = result.runs["phase_difference"]
    t = result.runs["sync"].t
    ax.plot(t, diffs["sync"], "k", lw=1.4, label="with the sync extension")
    ax.plot(t, diffs["paper"], "--", color="C2", lw=1.4, label="paper's equations only")
    thr = p["sync_threshold"]
    ax.axhspan(-thr, thr, color="C2", alpha=0.2, lw=0, label=f"|difference| < {thr:g} rad")
    m = result.metrics["sync"]
    if np.isfinite(m["resync_time_s"]):
        ax.axvline(p["coop_on_t"] + m["resync_time_s"], color="k", ls=":", lw=1)
        ax.annotate(
            f"resynchronised {m['resync_time_s']:.1f} s after cooperation returns",
            (p["coop_on_t"] + m["resync_time_s"], 1.2),
            textcoords="offset points",
            xytext=(-260, 0),
            fontsize=8,
        )
    for when, label in ((p["coop_off_t"], "off"), (p["coop_on_t"], "on")):
        for a in axes:
            a.axvline(when, color="0.3", lw=0.8)
        axes[2].annotate(
            f"cooperation {label}",
            (when, np.pi),
            fontsize=8,
            textcoords="offset points",
            xytext=(3, -12),
        )
    ax.set(
        xlabel="time (s)", ylabel=r"phase difference $\phi_1 - \phi_2$ (rad)", ylim=(-np.pi, np.pi)
    )
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.suptitle(
        f"Fig. 5 - periodic pair (Omega = {p['omega_1']:g} and {p['omega_2']:g} rad/s, "
        f"kappa = eta = {p['kappa']:g}), cooperation off at {p['coop_off_t']:g} s, "
        f"held {p['hold_t0']:g}-{p['hold_t1']:g} s, on at {p['coop_on_t']:g} s" + _robot(result)
    )
    fig.tight_layout()
    return _save(fig, path)


def fig6(result, path: str | Path) -> Path:
    """Internal force on the beam over time for the three runs, and the planned length error
    that causes it."""
    from coopdmp.experiments.fig6_forces import RUNS

    p = result.params
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    styles = {
        "off": ("C3", "-"),
        "planned": ("C0", "-"),
        "measured": ("0.4", "--"),
        "force": ("C2", "-"),
        "ilc": ("C4", "-"),
    }
    n_ilc = len(result.metrics["ilc"]["peak_by_repetition_N"])
    runs = list(RUNS) + [("ilc", True, "measured", f"force term + ILC, repetition {n_ilc}")]
    for key, _, _, label in runs:
        rec = result.runs[key]
        color, ls = styles[key]
        m = result.metrics[key]
        axes[0].plot(
            rec.t,
            rec.internal_force,
            ls,
            color=color,
            lw=1.5,
            label=f"{label} (peak {m['peak_internal_force_N']:.2f} N)",
        )
        plan = np.linalg.norm(rec.xd[:, 0] - rec.xd[:, 1], axis=1) - p["length"]
        axes[1].plot(rec.t, plan * 1e3, ls, color=color, lw=1.5, label=label)
    pl = result.metrics["planned"]
    axes[0].set(
        xlabel="time (s)",
        ylabel="internal force along the beam (N, + = tension)",
        title=f"cooperation lowers the peak by {pl['peak_reduction_pct']:.0f} %, "
        f"the RMS by {pl['rms_reduction_pct']:.0f} %",
    )
    axes[1].set(
        xlabel="time (s)",
        ylabel=r"planned length error $|x_{d1} - x_{d2}| - d_{12}$ (mm)",
        title="why: the DMP plans disagree with the beam",
    )
    for ax in axes:
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(
        f"Fig. 6 - beam ({p['length']:g} m, {p['mass']:g} kg) carried on spherical "
        f"grips; manipulator 2's demonstration ends {p['goal_offset'] * 100:g} cm further "
        f"out and {100 * (1 - p['time_scale']):.0f} % earlier" + _robot(result)
    )
    me = result.metrics["measured"]
    fig.text(
        0.5,
        0.01,
        "Finding: the reduction needs the DMP coupling computed from the plans. Computed from the "
        f"measured grips it does nothing ({me['peak_reduction_pct']:.1f} % lower peak):\n"
        "the rigid beam keeps the measured distance at d12, so the DMPs never see the violation.",
        ha="center",
        fontsize=8,
        style="italic",
    )
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return _save(fig, path)


def plate3(result, path: str | Path) -> Path:
    """Three carriers and a plate: the largest edge tension over time per condition (the push
    shaded), and each edge's peak tension per condition."""
    from coopdmp.experiments.plate3_forces import RUNS

    p = result.params
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), gridspec_kw=dict(width_ratios=(3, 2)))
    n_ilc = result.metrics["ilc"]["repetitions"]
    runs = [(key, label) for key, _, _, _, label in RUNS]
    runs.append(("ilc", f"force term + ILC after {n_ilc} practice carries"))
    colors = {"off": "C3", "planned": "C0", "measured": "0.4", "force": "C2", "ilc": "C4"}
    edges = [f"{i + 1}-{j + 1}" for i, j in result.metrics["edges"]]
    width = 0.8 / len(runs)
    for n, (key, label) in enumerate(runs):
        rec, m = result.runs[key], result.metrics[key]
        sl = _every(len(rec.t))
        largest = np.max(np.abs(np.asarray(rec.tensions)), axis=1)
        ls = "--" if key == "measured" else "-"
        axes[0].plot(
            rec.t[sl],
            largest[sl],
            ls,
            color=colors[key],
            lw=1.4,
            label=f"{label} (peak {m['peak_internal_force_N']:.2f} N)",
        )
        x = np.arange(len(edges)) + (n - (len(runs) - 1) / 2) * width
        axes[1].bar(x, m["peak_tension_by_edge_N"], width, color=colors[key], label=key)
    axes[0].axvspan(p["push_t0"], p["push_t1"], **PUSH, label="push")
    axes[0].set(
        xlabel="time (s)",
        ylabel="largest |edge tension| (N)",
        title="internal force on the plate, the largest over its three edges",
    )
    axes[1].set_xticks(np.arange(len(edges)), [f"edge {e}" for e in edges])
    axes[1].set(ylabel="peak |tension| (N)", title="per edge")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(
        f"Three carriers, a triangular plate ({p['side']:g} m sides, {p['mass']:g} kg) on "
        f"spherical grips;\ndemonstrations off by {p['goal_offset'] * 100:g} cm at the goals "
        f"(seed {p['seed']}); carrier {p['push_agent'] + 1} pushed with "
        f"{np.hypot(*p['push_force']):g} N"
    )
    fig.tight_layout()
    return _save(fig, path)


def rigid(result, path: str | Path) -> Path:
    """The rigid carry in 6-D: the largest internal force and moment over the two grips over
    time, per coupling."""
    from coopdmp.experiments.rigid_carry import RUNS

    p = result.params
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    colors = {"off": "C3", "position": "0.45", "orientation": "C1", "pose": "C0"}
    for key, label in RUNS:
        rec, m = result.runs[key], result.metrics[key]
        sl = _every(len(rec.t))
        ls = "--" if key == "position" else "-"
        axes[0].plot(rec.t[sl], np.asarray(rec.internal_force_norm)[sl], ls, color=colors[key],
                     lw=1.4, label=f"{label} (peak {m['peak_internal_force_N']:.3f} N)")
        axes[1].plot(rec.t[sl], np.asarray(rec.internal_moment)[sl], ls, color=colors[key],
                     lw=1.4, label=f"{label} (peak {m['peak_internal_moment_Nm']:.4f} N m)")
    axes[0].set(xlabel="time (s)", ylabel="max over grips |f_int| (N)", title="internal force")
    axes[1].set(xlabel="time (s)", ylabel="max over grips |m_int| (N m)", title="internal moment")
    for ax in axes:
        if p["settle"] > 0:
            # The carriers take up the beam's weight at the start poses: not in the metrics.
            ax.axvspan(0.0, p["settle"], color="0.85", alpha=0.6, lw=0, label="settling (not counted)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), frameon=False)
    fig.suptitle(
        f"{'Two 7-DoF arms' if p['robot'] == 'lwr' else 'Two carriers'} hold a {p['length']:g} m, "
        f"{p['mass']:g} kg beam rigidly and lift it while it turns "
        f"{p['turn_deg']:g} deg;\nrobot 2's demonstration ends {p['goal_offset'] * 100:g} cm out, "
        f"{p['orientation_offset_deg']:g} deg off and in {p['time_scale'] * 100:g} % of the time"
    )
    fig.tight_layout()
    return _save(fig, path)


#: Plot function per experiment name.
FIGURES = {"fig2": fig2, "fig4": fig4, "fig5": fig5, "fig6": fig6, "plate3": plate3, "rigid": rigid}


# --- Helpers for users' own runs ---------------------------------------------------------------


def _finish(fig, path):
    fig.tight_layout()
    if path is None:
        return fig
    _save(fig, path)
    return fig


def _check(obj, cls, name):
    from coopdmp._core import InvalidArgumentError

    if not isinstance(obj, cls):
        raise InvalidArgumentError(f"{name}: expected a coopdmp.{cls.__name__}, got {type(obj).__name__}")


def rollout(r, demo=None, path: str | Path | None = None):
    """One DMP rollout: each DoF over time (with the demonstration if given) and the phase.

    Parameters
    ----------
    r : coopdmp.Rollout
    demo : (t, y) tuple, optional
        The demonstration, ``t`` (T,) s and ``y`` (T, n) m, drawn dashed.
    path : str or Path, optional
        Write a PNG there; the figure is returned either way.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from coopdmp._core import Rollout

    _check(r, Rollout, "r")
    n = r.x.shape[1]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for d in range(n):
        axes[0].plot(r.t, r.x[:, d], color=f"C{d}", label=f"x[{d}]")
        if demo is not None:
            axes[0].plot(demo[0], np.asarray(demo[1])[:, d], "--", color=f"C{d}", lw=1, alpha=0.7)
    axes[0].set(xlabel="time (s)", ylabel="position (m)", title="rollout" + (" (dashed: demonstration)" if demo is not None else ""))
    phase = r.phase if r.phase.ndim == 1 else r.phase[:, 0]
    axes[1].plot(r.t, phase, "k")
    axes[1].set(xlabel="time (s)", ylabel="phase", title="canonical system")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return _finish(fig, path)


def team(r, formation=None, path: str | Path | None = None):
    """A team rollout: paths in the plane of the first two DoFs, the formation error per edge
    over time (given the formation), the phases and the coupling norms.

    Parameters
    ----------
    r : coopdmp.TeamRollout
    formation : coopdmp.Formation, optional
        Plot ``|x_i - x_j| - d_ij`` (m) per edge.
    path : str or Path, optional
        Write a PNG there; the figure is returned either way.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from coopdmp._core import Formation, InvalidArgumentError, TeamRollout

    _check(r, TeamRollout, "r")
    if formation is not None:
        _check(formation, Formation, "formation")
        if formation.n_agents != r.x.shape[1]:
            raise InvalidArgumentError(
                f"formation: expected {r.x.shape[1]} agents like the rollout, got {formation.n_agents}"
            )
    N, n = r.x.shape[1], r.x.shape[2]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for a in range(N):
        if n >= 2:
            axes[0].plot(r.x[:, a, 0], r.x[:, a, 1], color=f"C{a}", label=f"agent {a}")
            axes[0].plot(*r.x[0, a, :2], "o", color=f"C{a}", ms=4)
            axes[0].plot(*r.x[-1, a, :2], "s", color=f"C{a}", ms=4)
        else:
            axes[0].plot(r.t, r.x[:, a, 0], color=f"C{a}", label=f"agent {a}")
    axes[0].set(xlabel="x[0] (m)" if n >= 2 else "time (s)", ylabel="x[1] (m)" if n >= 2 else "x (m)",
                title="paths (o start, s end)")
    if n >= 2:
        axes[0].axis("equal")
    if formation is not None:
        for i, j, d, _ in formation.edges:
            err = np.linalg.norm(r.x[:, i] - r.x[:, j], axis=-1) - d
            axes[1].plot(r.t, err * 1e3, label=f"edge {i}-{j}")
        axes[1].set(title="formation error")
        axes[1].legend(fontsize=8)
    else:
        for a in range(N):
            axes[1].plot(r.t, np.linalg.norm(r.coupling[:, a], axis=-1) * 1e3, color=f"C{a}")
        axes[1].set(title="coupling |c_i| (no formation given)")
    axes[1].set(xlabel="time (s)", ylabel="mm")
    for a in range(N):
        axes[2].plot(r.t, r.phase[:, a, 0], color=f"C{a}")
    axes[2].set(xlabel="time (s)", ylabel="phase (DoF 0)", title="phases")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return _finish(fig, path)


def scene(records, path: str | Path | None = None):
    """A scene run: the grip forces, the internal force along the object, the formation error,
    with the held intervals shaded.

    Parameters
    ----------
    records : coopdmp.SceneRecords
    path : str or Path, optional
        Write a PNG there; the figure is returned either way.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from coopdmp._core import SceneRecords

    _check(records, SceneRecords, "records")
    r = records
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for g in range(r.x.shape[1]):
        axes[0].plot(r.t, np.linalg.norm(r.grip_force[:, g], axis=-1), color=ARM[g % 2], label=f"grip {g}")
        held = r.held[:, g]
        if held.any():
            for ax in axes:
                ax.fill_between(r.t, 0, 1, where=held, transform=ax.get_xaxis_transform(), **HOLD)
    axes[0].set(xlabel="time (s)", ylabel="|grip force| (N)", title="grip forces")
    axes[1].plot(r.t, r.internal_force, "k")
    axes[1].axhline(0, color="0.5", lw=0.6)
    axes[1].set(xlabel="time (s)", ylabel="N (+ = tension)", title="internal force")
    axes[2].plot(r.t, r.formation_error * 1e3, "k")
    axes[2].set(xlabel="time (s)", ylabel="mm", title="formation error")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return _finish(fig, path)


def animate(runs, path: str | Path, *, fps: int = 20, max_frames: int = 150) -> Path:
    """An animation (GIF, or MP4 with H.264) of one or more scene runs side by side: the grips,
    the object between them, the plans (dotted) and the grip forces (arrows,
    ``FORCE_ARROW_M_PER_N`` m per N), seen along the axis in which the grips move least.

    The static part of each frame is drawn once and the moving artists blitted over it, so a
    frame costs a few milliseconds rather than a full figure draw.

    Parameters
    ----------
    runs : SceneRecords or dict name -> SceneRecords
    path : str or Path
        A ``.gif`` file, or an ``.mp4`` file (encoded by ffmpeg: the one of the ``video`` extra,
        imageio-ffmpeg, else an ``ffmpeg`` on PATH).
    fps : int
        Frames per second of the file (the animation plays in real time, thinned to fit).
    max_frames : int
        At most this many frames (longer runs are then shown faster than real time).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InvalidArgumentError
        For runs that are not SceneRecords, a bad ``fps`` or ``max_frames``, or another suffix.
    MissingExtraError
        For an ``.mp4`` with neither imageio-ffmpeg nor an ``ffmpeg`` on PATH.
    RuntimeError
        If ffmpeg fails to encode the frames (its message included).
    """
    from PIL import Image

    from coopdmp._core import InvalidArgumentError, SceneRecords

    if isinstance(runs, SceneRecords):
        runs = {"run": runs}
    if not isinstance(runs, dict) or not runs or not all(isinstance(v, SceneRecords) for v in runs.values()):
        raise InvalidArgumentError("runs: expected SceneRecords or a non-empty dict of them")
    for name, value in (("fps", fps), ("max_frames", max_frames)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise InvalidArgumentError(f"{name}: expected a positive int, got {value!r}")
    path = Path(path)
    if path.suffix not in (".gif", ".mp4"):
        raise InvalidArgumentError(f"path: expected a .gif or .mp4 file, got {str(path)!r}")
    ffmpeg = _ffmpeg() if path.suffix == ".mp4" else None
    recs = list(runs.items())
    every = np.concatenate([r.x.reshape(-1, 3) for _, r in recs] + [r.xd.reshape(-1, 3) for _, r in recs])
    view = np.sort(np.argsort(np.ptp(every, axis=0))[1:])  # drop the axis with the least motion
    lo, hi = every[:, view].min(axis=0), every[:, view].max(axis=0)
    # A square window around everything that moves, so that the panel keeps its shape.
    half = 0.55 * max(float((hi - lo).max()), 0.1)
    centre = 0.5 * (lo + hi)
    lo, hi = centre - half, centre + half
    duration = max(float(r.t[-1]) for _, r in recs)
    frames = int(min(max_frames, max(2, np.ceil(duration * fps))))
    times = np.linspace(0.0, duration, frames)
    fig, axes = plt.subplots(1, len(recs), figsize=(5 * len(recs), 4.6), squeeze=False)
    panels = []
    for ax, (name, r) in zip(axes[0], recs):
        for g in range(r.x.shape[1]):
            ax.plot(r.xd[:, g, view[0]], r.xd[:, g, view[1]], ":", color=ARM[g % 2], lw=1)
        beam, = ax.plot([], [], "-", color="0.3", lw=4, solid_capstyle="round", animated=True)
        grips, = ax.plot([], [], "o", color="k", ms=6, animated=True)
        zeros = np.zeros(r.x.shape[1])
        arrows = ax.quiver(zeros, zeros, zeros, zeros, color="C1", angles="xy", scale_units="xy",
                           scale=1.0 / FORCE_ARROW_M_PER_N, width=0.006, animated=True)
        label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8, animated=True,
                        bbox=dict(facecolor="white", alpha=0.8, lw=0))
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]),
               xlabel=f"{'xyz'[view[0]]} (m)", ylabel=f"{'xyz'[view[1]]} (m)", title=name)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        panels.append((r, beam, grips, arrows, label))
    fig.tight_layout()
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k in range(frames):
        canvas.restore_region(background)
        for r, beam, grips, arrows, label in panels:
            i = min(int(np.searchsorted(r.t, times[k])), len(r.t) - 1)
            p = r.x[i][:, view]
            beam.set_data(p[:, 0], p[:, 1])
            grips.set_data(p[:, 0], p[:, 1])
            arrows.set_offsets(p)
            f = r.grip_force[i][:, view]
            arrows.set_UVC(f[:, 0], f[:, 1])
            label.set_text(f"t = {r.t[i]:.2f} s   internal force {r.internal_force[i]:+.2f} N")
            for artist in (beam, arrows, grips, label):
                fig.draw_artist(artist)
        rgb = np.asarray(canvas.buffer_rgba())[..., :3].copy()
        images.append(rgb if ffmpeg else Image.fromarray(rgb).quantize(colors=64))
    plt.close(fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    if ffmpeg:
        _encode_mp4(ffmpeg, images, path, fps)
    else:
        images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
    return path


def _ffmpeg() -> str:
    """The ffmpeg executable: imageio-ffmpeg's (the ``video`` extra), else one on PATH."""
    import shutil

    from coopdmp._extras import MissingExtraError, require

    try:
        return require("imageio_ffmpeg", "video", "coopdmp.plot.animate to .mp4").get_ffmpeg_exe()
    except MissingExtraError:
        found = shutil.which("ffmpeg")
        if found is None:
            raise
        return found


def _encode_mp4(ffmpeg: str, frames: list, path: Path, fps: int) -> None:
    """Pipes RGB frames (equal (h, w, 3) uint8 arrays) through ffmpeg into an H.264 MP4 of
    ``fps`` frames per second (yuv420p, padded to even sides, which that format needs)."""
    import subprocess

    h, w = frames[0].shape[:2]
    cmd = [
        ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
        "-r", str(fps), "-i", "-", "-an", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264",
        "-pix_fmt", "yuv420p", "-movflags", "+faststart", str(path),
    ]
    done = subprocess.run(cmd, input=b"".join(f.tobytes() for f in frames), capture_output=True, timeout=300)
    if done.returncode != 0:
        raise RuntimeError(f"ffmpeg could not write {path}: {done.stderr.decode(errors='replace').strip()}")


#: Length of a force arrow in an animation per newton (m/N).
FORCE_ARROW_M_PER_N = 0.01
