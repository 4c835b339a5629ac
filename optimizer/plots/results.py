"""Plots written with an optimisation result.

- ``objective_vs_<axle>_<param>.png``: each objective scenario's objective against
  one searched parameter, the others at that scenario's optimum (as in the URE05e
  study's figures 3.2-3.9), with its optimum, infeasible points crossed out, the
  window shaded, and a search bound that an optimum or a window edge sits on
  (``at_bound`` in the result) drawn as a red dashed line with what sits there;
- ``damper_curves.png``: per searched axle, the current and recommended force–velocity
  curves, the window band and lines of constant damping ratio;
- ``damper_velocity_histogram.png``: damper-velocity histograms of baseline and
  recommendation on the first objective scenario;
- ``step_steer.png``: yaw-rate and lateral-acceleration traces of baseline and
  recommendation, when the job has a step steer whose runner returns traces.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from damperopt.optimizer.plots.dampers import draw_force_velocity  # noqa: E402

__all__ = ["write_result_plots"]

UNITS = {"c": "N s/m", "c_high": "N s/m", "e_d": "-", "knee": "m/s", "progressivity": "-"}


def _objective_plots(out: Path, lines: dict, result: dict, metric: str) -> list[str]:
    names = []
    metrics = {r["name"]: r.get("metric", metric) for r in result["scenarios"]}
    one_metric = len(set(metrics.values())) <= 1
    # a normalised job: each line over its scenario's baseline value, as the weighted objective takes it
    scale = {r["name"]: r.get("normaliser") or 1.0 for r in result["scenarios"]}
    normalised = any("normaliser" in r for r in result["scenarios"])
    for name, per_sc in lines.items():
        axle, p = name.split(".", 1)
        fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
        for k, (sc, (x, f, ok)) in enumerate(per_sc.items()):
            x, f, ok = np.array(x), np.array(f) / scale.get(sc, 1.0), np.array(ok, bool)
            ax.plot(x, f, "-", color=f"C{k}", lw=1.5, label=sc if one_metric else f"{sc} ({metrics.get(sc, metric)})")
            ax.plot(x[~ok], f[~ok], "x", color=f"C{k}", ms=6)
            opt = next((r["optimum"].get(axle, {}).get(p) for r in result["scenarios"] if r["name"] == sc), None)
            if opt is None:  # pragma: no cover - every line belongs to a reported scenario
                i = int(np.argmin(np.where(ok, f, np.inf)))
                opt = x[i]
            ax.plot(opt, np.interp(opt, x, f), "o", color=f"C{k}", ms=7, mfc="white")
        win = result["windows"].get(axle, {}).get(p)
        if win:
            ax.axvspan(win[0], win[1], color="C2", alpha=0.15, label="window")
        for flag in result.get("at_bound", []):
            if flag["axle"] == axle and flag["parameter"] == p:
                ax.axvline(flag["search_bound"], color="red", ls="--", lw=1.5,
                           label=f"at search bound: {', '.join(flag['what'])}")
        ax.set_xlabel(f"{axle} {p} [{UNITS.get(p, '')}]")
        ax.set_ylabel("objective over its baseline value [-]" if normalised else
                      f"objective: mean {metric} [-]" if one_metric else "objective: each scenario's metric (legend)")
        ax.set_title(f"Objective against {axle} {p} (others at each scenario's optimum, o; x = infeasible)",
                     fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fname = f"objective_vs_{axle}_{p}.png"
        fig.savefig(out / fname)
        plt.close(fig)
        names.append(fname)
    return names


def _damper_plot(out: Path, base, rec_vehicle, result: dict, axles) -> str:
    fig, axs = plt.subplots(1, len(axles), figsize=(7 * len(axles), 5), dpi=110, squeeze=False)
    for ax, a in zip(axs[0], axles):
        rev = result["revalving"]["axles"][a]["rows"]
        v = np.array([r["velocity_m_s"] for r in rev])
        vv = np.concatenate([-v[::-1], [0.0], v])
        lo = np.concatenate([-np.array([r["rebound_max_N"] for r in rev])[::-1], [0.0],
                             [r["compression_min_N"] for r in rev]])
        hi = np.concatenate([-np.array([r["rebound_min_N"] for r in rev])[::-1], [0.0],
                             [r["compression_max_N"] for r in rev]])
        draw_force_velocity(ax, {"current": getattr(base, a).damper, "recommended": getattr(rec_vehicle, a).damper},
                            critical_damping=result["windows"][a].get("critical_damping"), v_max=float(v.max()),
                            band=(vv, lo, hi), title=f"{a} damper (at the shaft)")
    fig.tight_layout()
    fig.savefig(out / "damper_curves.png")
    plt.close(fig)
    return "damper_curves.png"


def _histogram(out: Path, base_raw, rec_raw, scenario_name: str) -> str | None:
    from damperopt.models.metrics import VELOCITY_BIN_EDGES

    if "damper_velocity_histogram" not in base_raw:
        return None
    hb, hr = base_raw["damper_velocity_histogram"][0], rec_raw["damper_velocity_histogram"][0]
    wheels = base_raw.wheels
    edges = np.asarray(VELOCITY_BIN_EDGES) * 1e3
    width = edges[1] - edges[0]
    centres = np.concatenate([[edges[0] - width / 2], (edges[:-1] + edges[1:]) / 2, [edges[-1] + width / 2]])
    fig, axs = plt.subplots(1, len(wheels), figsize=(6 * len(wheels), 4), dpi=110, squeeze=False)
    for ax, j, w in zip(axs[0], range(len(wheels)), wheels):
        ax.bar(centres - width * 0.2, hb[j] * 100, width=width * 0.4, label="current")
        ax.bar(centres + width * 0.2, hr[j] * 100, width=width * 0.4, label="recommended")
        ax.set_xlabel("damper velocity [mm/s] (compression +; end bins open)")
        ax.set_ylabel("share of time [%]")
        ax.set_title(f"{scenario_name}: {w}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "damper_velocity_histogram.png")
    plt.close(fig)
    return "damper_velocity_histogram.png"


def _step_steer(out: Path, job, base_raw_all, rec_raw_all) -> str | None:
    for sc, b, r in zip(job.scenarios, base_raw_all, rec_raw_all):
        if b.step_steer is not None and b.traces is not None and r.traces is not None:
            fig, axs = plt.subplots(2, 1, figsize=(7, 6), dpi=110, sharex=True)
            for raw, label in ((b, "current"), (r, "recommended")):
                t = np.asarray(raw.traces["time"])
                axs[0].plot(t, np.asarray(raw.traces["yaw_rate"])[0], label=label)
                axs[1].plot(t, np.asarray(raw.traces["lateral_acceleration"])[0], label=label)
            axs[0].set_ylabel("yaw rate [rad/s]")
            axs[1].set_ylabel("lateral acceleration [m/s²]")
            axs[1].set_xlabel("time [s]")
            for ax in axs:
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=8)
            axs[0].set_title(f"{sc.name}: step steer")
            fig.tight_layout()
            fig.savefig(out / "step_steer.png")
            plt.close(fig)
            return "step_steer.png"
    return None


def write_result_plots(out: Path, job, base, rec_vehicle, lines, result, base_raw, rec_raw) -> list[str]:
    """Write the result plots into ``out``; return their file names.

    ``result`` is the result document (:class:`~optimizer.result.JobResult` as JSON
    types); ``base_raw`` and ``rec_raw`` the baseline's and the recommendation's
    :class:`~models.scenario_registry.ScenarioRun` of each scenario of the job.
    """
    names = _objective_plots(out, lines, result, job.objective.metric)
    names.append(_damper_plot(out, base, rec_vehicle, result, list(job.search.axles)))
    first = next(k for k, s in enumerate(job.scenarios) if s.role == "objective")
    h = _histogram(out, base_raw[first], rec_raw[first], job.scenarios[first].name)
    if h:
        names.append(h)
    s = _step_steer(out, job, base_raw, rec_raw)
    if s:
        names.append(s)
    return names
