"""(c) The dt bias of every observable: each setting's replicas pooled, the bias fitted over the
settings and expressed in units of the production run's statistical error."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from kinwave.analysis import dt_bias
from kinwave.studies.md_speed_vs_error.observables import Observables, at_density, common_densities
from kinwave.studies.md_speed_vs_error.setting import Setting, key


def _pooled_getters(rhos: np.ndarray) -> dict[str, Callable[[list[Observables]], tuple[list[float], list[float], list[float]]]]:
    """Per observable: (values, errors, pooling weights) over a setting's replicas: equal weights for
    the mean velocity (equal-length runs), the sample numbers for j(rho)."""
    def velocity(runs: list[Observables]):
        return [o.mean_velocity for o in runs], [o.mean_velocity_err for o in runs], [1.0] * len(runs)

    def flux(rho: float):
        def get(runs: list[Observables]):
            v, e, n = zip(*(at_density(o.curve, rho) for o in runs))
            return list(v), list(e), [float(x) for x in n]
        return get

    return {"mean_velocity": velocity, **{f"j(rho={r:g})": flux(float(r)) for r in rhos}}


def bias_table(settings: list[Setting], obs: dict[str, list[Observables]], *, reference: Setting,
               min_samples: int, order: dict[str, float], run_length: float,
               production_length: float) -> dict[str, object]:
    """Pool each setting's replicas (:func:`kinwave.analysis.dt_bias.combine`), fit every observable over the settings
    (:func:`kinwave.analysis.dt_bias.fit_dt_bias`, each setting weighted by its own pooled error) and express each setting's
    bias, and its bound |bias| + 2 sigma, in units of sigma_stat, the statistical error of the
    scene's production run: the reference's pooled error times sqrt(its effective duration /
    ``production_length``), the effective duration being (replicas) x ``run_length`` (s of steady
    record per run; ``production_length`` that of the production run)."""
    scale = {key(s): math.sqrt(len(obs[key(s)]) * run_length / production_length) for s in settings}
    rhos = common_densities([[o.curve for o in obs[key(s)]] for s in settings], min_samples)
    rows: dict[str, dict] = {key(s): {"integrator": s[0], "dt": s[1], "replicas": len(obs[key(s)]),
                                      "effective_duration_s": len(obs[key(s)]) * run_length,
                                      "stat_scale": scale[key(s)], "value": {}, "bias": {},
                                      "bias_over_stat": {}} for s in settings}
    fits = {}
    for name, get in _pooled_getters(rhos).items():
        raw = {key(s): get(obs[key(s)]) for s in settings}
        pooled = {k: dt_bias.combine(v, e, w) for k, (v, e, w) in raw.items()}
        points = ([s[0] for s in settings], [s[1] for s in settings],
                  [pooled[key(s)][0] for s in settings], [pooled[key(s)][1] for s in settings])
        fit = dt_bias.fit_dt_bias(*points, order)
        stat = pooled[key(reference)][1] * scale[key(reference)]
        lines = {i: dt_bias.line_check(*points, order, i)
                 for i in fit.names
                 if sum(s[0] == i for s in settings) >= 3 and len(settings) >= len(fit.names) + 3}
        chi2, dof = map(sum, zip(*(dt_bias.scatter_chi2(v, e, pooled[k][0]) for k, (v, e, _) in raw.items())))
        per_run = [x * math.sqrt(run_length / production_length) for _, e, _ in raw.values() for x in e]
        fits[name] = {"limit": fit.limit, "limit_err": fit.limit_err, "slope": fit.slope,
                      "slope_err": fit.slope_err, "order": fit.order, "chi2_dof": fit.chi2_dof,
                      "dof": len(settings) - 1 - len(fit.names), "sigma_stat": stat,
                      # diagnostics: sigma_stat from every run, and the replicas' scatter against their errors
                      "sigma_stat_all_runs": float(np.sqrt(np.mean(np.square(per_run)))),
                      "replica_chi2_dof": chi2 / dof if dof else float("nan"), "replica_dof": dof,
                      "line_check": lines}
        for s in settings:
            k = key(s)
            b, e = fit.bias(s[0], s[1])
            rows[k]["value"][name] = {"value": pooled[k][0], "err": pooled[k][1]}
            rows[k]["bias"][name] = {"bias": b, "bias_err": e, "sigma_stat": stat,
                                     "point_over_stat": abs(b) / stat,
                                     "own_sigma_stat": pooled[k][1] * scale[k]}
            rows[k]["bias_over_stat"][name] = (abs(b) + 2 * e) / stat
    for r in rows.values():
        r["worst_observable"] = max(r["bias_over_stat"], key=r["bias_over_stat"].get)
        r["worst"] = r["bias_over_stat"][r["worst_observable"]]
        r["worst_point_observable"] = max(r["bias"], key=lambda n: r["bias"][n]["point_over_stat"])
        r["worst_point_over_stat"] = r["bias"][r["worst_point_observable"]]["point_over_stat"]
    checks = [(n, c) for n, f in fits.items() for c in f["line_check"].values()]
    worst_line = {i: max(((n, c) for n, c in checks if c["integrator"] == i), key=lambda x: abs(x[1]["z"]))
                  for i in {c["integrator"] for _, c in checks}}
    return {"fits": fits, "settings": rows, "compared_densities": rhos.tolist(),
            "line_check_worst": {i: {"observable": n, "z": c["z"], "chi2_dof": c["chi2_dof"]}
                                 for i, (n, c) in sorted(worst_line.items())}}
