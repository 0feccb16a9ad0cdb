"""The Pareto figure of stage md_speed_vs_error: error against cost, one curve per integrator and
error measure (kinwave.studies.md_speed_vs_error)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

if TYPE_CHECKING:
    from kinwave.studies.md_speed_vs_error.result import SpeedVsError

# (panel, [(result section, field, line style, label suffix)], title)
_MEASURES = (("trajectory", [("rms_deviation_over_radius", "-", "")], "(a) trajectory deviation / a at the horizon"),
             ("energy", [("relative_error", "-", " balance residual"),
                         ("dissipation_error", "--", " dissipation vs reference")],
              "(b) energy: residual and dissipation error / dissipated energy"),
             ("observables", [("worst", "-", "")], "(c) observable bias bound / statistical error"))
_STYLE = {"verlet": ("tab:blue", "o"), "gear5": ("tab:red", "s")}


def pareto(result: SpeedVsError, *, cost: dict[str, float], cost_label: str) -> Figure:
    """Three panels (the measures) of error against ``cost`` (per setting key, labelled
    ``cost_label``); each point labelled by its dt; the recommended setting circled, the scene's
    current setting starred."""
    fig = Figure(figsize=(13, 4.6), layout="constrained")
    axes = fig.subplots(1, 3)
    rec = result.recommended_key
    cur = result.current_config["key"]
    for ax, (measure, lines, title) in zip(axes, _MEASURES):
        rows = result.bias_rows if measure == "observables" else getattr(result, measure)
        field = lines[0][0]
        for integ, (colour, marker) in _STYLE.items():
            for name, style, suffix in lines:
                pts = sorted((cost[k], r[name], r["dt"], r.get("replicas")) for k, r in rows.items()
                             if isinstance(r, dict) and r.get("integrator") == integ and k in cost)
                if not pts:
                    continue
                xs, ys, _, _ = zip(*pts)
                ax.loglog(xs, ys, marker=marker, color=colour, ls=style, label=integ + suffix)
                if name == field:
                    for x, y, dt, n in pts:
                        ax.annotate(f"{dt:.3g}" + (f" x{n}" if n else ""), (x, y), fontsize=6, xytext=(3, 3),
                                    textcoords="offset points")
        for k, style in ((rec, dict(s=160, facecolors="none", edgecolors="k", label="recommended")),
                         (cur, dict(s=120, marker="*", color="gold", edgecolors="k", label="conf/md_run.yaml"))):
            if k in rows and k in cost:
                ax.scatter([cost[k]], [rows[k][field]], zorder=5, **style)
        if measure == "observables":
            ax.axhline(result.recommendation["fraction"], color="grey", ls="--", lw=1,
                       label="accepted below")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(cost_label)
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"MD speed against error, paper scene (rho0 = {result.scene['rho0']:g}, "
                 f"W = {result.scene['W']:g}, L = {result.scene['L']:g}, N = {result.scene['N']}); "
                 "labels: dt (s); in (c) dt x the number of independent runs", fontsize=10)
    return fig
