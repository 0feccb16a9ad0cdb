"""The recommendation: by one rule, the setting each scene should use, and the verdict on the
setting the scene's production run uses now."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from kinwave.analysis import dt_bias
from kinwave.md.scene import Scene
from kinwave.md.state import State
from kinwave.studies.md_speed_vs_error.cost import COST_UNIT, survives


def rule(*, fraction: float, stability_margin: float, production_s: float, stability_s: float) -> str:
    """The rule in words, as the result states it."""
    return (f"cheapest setting ({COST_UNIT}: step_cost / dt) whose fitted |bias| + 2 sigma is below "
            f"{fraction} x the statistical error of the scene's {production_s:g} s production "
            f"run for the mean velocity and every compared j(rho), and whose integrator survives "
            f"{stability_margin} x its dt for {stability_s:g} s from the scene's steady state")


def safe_choice(rows: list[dict], state: State, scene: Scene, conf: Mapping[str, Any]) -> dict | None:
    """The cheapest accepted row (:func:`kinwave.analysis.dt_bias.recommend`) whose integrator still
    survives stability_margin x its dt from ``state`` for the stability scan's duration."""
    rec_conf = conf["recommendation"]

    def survives_margin(r: dict) -> bool:
        return survives(state, scene.tube, scene.grains, integrator=r["integrator"],
                        dt=r["dt"] * rec_conf["stability_margin"], duration=conf["stability"]["duration"],
                        max_overlap=scene.max_overlap)[0]

    r = dt_bias.recommend(rows, fraction=rec_conf["fraction"], accept=survives_margin)
    return None if r is None else {"key": r["key"], "integrator": r["integrator"], "dt": r["dt"],
                                   "worst_bias_over_stat": r["worst"], "worst_observable": r["worst_observable"]}


def recommendation(rows: list[dict], *, state: State, sweep_states: Mapping[str, State], scene: Scene,
                   conf: Mapping[str, Any], reference_key: str, line_check: dict) -> dict[str, Any]:
    """The recommended setting of the scene (steady state ``state``) and of every sweep scene
    (``sweep_states``, by label), from the bias rows (each with its ``key``, verdict and model
    ``cost``); whether the choice is resolution-limited, i.e. a cheaper setting than the choice
    fails only by its error bar (its point estimate of |bias| is below the fraction), so more
    data could still change the choice. The reference has the smallest bias bound by
    construction; it is a genuine choice only when every cheaper setting is biased by its point
    estimate alone. ``line_check`` (the largest |z| of a dt^2 term added to each integrator's
    line) is a diagnostic carried along, not part of the rule."""
    rec_conf = conf["recommendation"]
    out: dict[str, Any] = {
        "fraction": rec_conf["fraction"], "stability_margin": rec_conf["stability_margin"],
        "rule": rule(fraction=rec_conf["fraction"], stability_margin=rec_conf["stability_margin"],
                     production_s=scene.duration, stability_s=conf["stability"]["duration"]),
        "paper_scene": safe_choice(rows, state, scene, conf),
        "sweep_scenes": {label: safe_choice(rows, s, scene, conf) for label, s in sweep_states.items()}}
    rec = out["paper_scene"]
    chosen = None if rec is None else next(r for r in rows if r["key"] == rec["key"])
    unresolved = dt_bias.unresolved_cheaper(rows, chosen, fraction=rec_conf["fraction"])
    out["resolution_limited"] = bool(unresolved)
    out["unresolved_cheaper"] = unresolved
    out["is_reference"] = rec is not None and rec["key"] == reference_key
    out["line_check"] = line_check
    return out


def current_setting(rows: Mapping[str, dict], cost: Mapping[str, float], recommended: dict | None, *,
                    current_key: str, integrator: str, dt: float) -> dict[str, Any]:
    """The verdict on the scene's current setting (``current_key``): whether it is the
    recommendation, its model cost over the recommended one's, and its bias row's verdict."""
    row = rows.get(current_key)
    return {"key": current_key, "integrator": integrator, "dt": dt,
            "matches_recommendation": recommended is not None and recommended["key"] == current_key,
            "cost_over_recommended": (cost[current_key] / cost[recommended["key"]]
                                      if recommended is not None and current_key in cost else None),
            "accepted": row is not None and row["verdict"] == "accepted",
            **({f: row[f] for f in ("verdict", "worst", "worst_observable", "worst_point_over_stat",
                                    "worst_point_observable")} if row is not None else {})}
