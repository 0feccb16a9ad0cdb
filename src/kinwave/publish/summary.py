"""The report's summary: a tally of the verdicts, then plain sentences, each generated from a stage
output with its error bar, under three heads: what reproduced, what did not, what is new.

Every sentence is a function of the outputs (the report's rows, or the files named in
conf/report.yaml ``summary.sources``) and of the one verdict threshold ``sigma``
(conf/verdict.yaml): change an output and the sentence changes. A source that is missing or
lacks a key gives a sentence that says so instead of a number.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from kinwave.analysis.flux_result import FluxDensity
from kinwave.render.report_page import format_pm
from kinwave.publish.report import VERDICT_KINDS, Row, verdict, verdict_kind

HEADS = ("reproduced", "not reproduced", "new")


def tally(rows: list[Row]) -> str:
    """'N rows: a agree, w agree weakly, d differ, n without a stated error, ...' (zero counts left out)."""
    counts = {k: 0 for k in VERDICT_KINDS}
    for r in rows:
        counts[verdict_kind(r.verdict)] += 1
    words = {"agrees": "agree", "weak": "agree only weakly (the paper's error bar does not exclude 0)",
             "differs": "differ", "no error stated": "have no error stated on one side (both numbers shown)",
             "extrapolated": "get no verdict (an extrapolation)", "missing": "have no number"}
    singular = {"extrapolated": "gets no verdict (an extrapolation)"}  # the verbs that agree with a count of 1
    parts = [f"{counts[k]} {singular.get(k, words[k]) if counts[k] == 1 else words[k]}"
             for k in VERDICT_KINDS if counts[k]]
    return f"Of the {len(rows)} numbers of the paper compared below, " + ", ".join(parts) + "."


def _z_text(value: float, error: float, other: float, other_error: float, sigma: float) -> str:
    return verdict(value, error, other, other_error, sigma)[1]


class NotProduced(Exception):
    """An output a sentence needs is not there (yet)."""


def _need(src: dict[str, Any], name: str) -> Any:
    if name not in src:
        raise NotProduced(name)
    return src[name]


def _row(rows: list[Row], starts: str) -> Row | None:
    return next((r for r in rows if r.quantity.startswith(starts)), None)


def interfaces(rows: list[Row], _src: dict[str, Any], sigma: float) -> str:
    """Reproduced: the interface model, from its two rows with a verdict (M(0), the count of Fig. 3b)."""
    m0, count = _row(rows, "Contrast at t = 0"), _row(rows, "Interfaces left")
    if m0 is None or count is None or m0.value is None or count.value is None:
        return "The interface model (Figs. 3-4): its rows have no number."
    return (f"The interface model (Figs. 3-4): the contrast M(0)/W = {format_pm(m0.value, m0.error)} against the "
            f"exact {m0.paper_value:.4g} ({m0.verdict}); {format_pm(count.value, count.error)} interfaces left at "
            f"Fig. 3b's time where the paper's one run has {count.paper_value:g} ({count.verdict}).")


def waves(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Reproduced: density waves whose speed U is not the flow's v_mean and changes sign with rho0."""
    sweep, sens = _need(src, "wave_velocity"), _need(src, "wave_sensitivity")
    pts = sorted((float(r["rho0"]), float(r["U"]), float(r["U_err"])) for r in sweep)
    (r_lo, u_lo, e_lo), (r_hi, u_hi, e_hi) = pts[0], pts[-1]
    base = sens["variants"]["baseline"]
    far = min(abs(p["U"] - p["v_mean"]) / math.hypot(p["U_err"], p["v_mean_err"]) for p in base.values())
    sign = "changes sign" if u_lo * u_hi < 0 and abs(u_lo) > sigma * e_lo and abs(u_hi) > sigma * e_hi \
        else "does not change sign"
    return (f"Density waves that are not the flow: U = {format_pm(u_lo, e_lo)} cm/s at rho0 = {r_lo:g} and "
            f"{format_pm(u_hi, e_hi)} at {r_hi:g} (the sweep), so U {sign} with rho0, while the grains fall at "
            f"every density; U differs from the mean flow velocity v_mean by at least {far:.0f} combined errors at "
            f"each of the paper's densities (wave_sensitivity, baseline).")


def _flux_density(src: dict[str, Any]) -> FluxDensity:
    """The flux stage's result, parsed by its own type (a missing key: ValueError naming it)."""
    return FluxDensity.from_json(_need(src, "flux_density"))


def flux_shape(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Reproduced (or not): a traffic-like j(rho), |j| largest inside the sampled range."""
    flux = _flux_density(src)
    c = flux.long
    pts = [(r, abs(j), e) for r, j, e, n in zip(c.rho, c.j, c.j_err, c.n) if n >= flux.min_samples]
    top = max(pts, key=lambda p: p[1])
    first, last = pts[0], pts[-1]
    rises = top[1] - first[1] > sigma * math.hypot(top[2], first[2])
    falls = top[1] - last[1] > sigma * math.hypot(top[2], last[2])
    shape = "traffic-like" if rises and falls else "not traffic-like"
    return (f"The flux-density relation (Fig. 2) is {shape}: |j| = {format_pm(first[1], first[2])} at rho = "
            f"{first[0]:g}, {format_pm(top[1], top[2])} at its largest (rho = {top[0]:g}) and "
            f"{format_pm(last[1], last[2])} at rho = {last[0]:g} (cm^-1 s^-1).")


def scale(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Not reproduced: |U|, the paper's U a uniform multiple s of ours; and the readings of the model."""
    sens = _need(src, "wave_sensitivity")
    fit = sens["paper_scale"]["baseline"]["fit"]
    scaled = f"error scaled by sqrt(chi2/dof) = sqrt({fit['chi2_dof']:.1f})" if fit["chi2_dof"] > 1 else \
        f"chi2/dof = {fit['chi2_dof']:.1f}"
    names = [n for n, sc in sens["paper_scale"].items() if sc.get("explains")]
    readings = (f"{len(names)} of the {len(sens['paper_scale'])} variants of wave_sensitivity ({', '.join(names)})"
                if names else f"none of the {len(sens['paper_scale'])} variants of wave_sensitivity (mass, damping, "
                "wall mass, integrator and its c0, dt)")
    return (f"The size of U: the paper's U is s = {format_pm(fit['s'], fit['s_err_scaled'])} times ours over its "
            f"{fit['dof'] + 1} densities ({scaled}); {readings} give a uniform factor "
            f"{sens['factor']:g} together with the paper's zero of U.")


def zero(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Not reproduced: where U changes sign, ours against the paper's (both interpolated)."""
    sens = _need(src, "wave_sensitivity")
    b = sens["paper_scale"]["baseline"]
    text = _z_text(b["zero"], b["zero_err"], b["paper_zero"], b["paper_zero_err"], sigma)
    return (f"The zero of U: ours at rho0 = {format_pm(b['zero'], b['zero_err'])}, the paper's at "
            f"{format_pm(b['paper_zero'], b['paper_zero_err'])} (its four points, interpolated alike): {text}.")


def extremum(rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Not reproduced: the density of the flux extremum, measured curve and parabola, against the paper's."""
    flux = _flux_density(src)
    return (f"The flux extremum: the measured j(rho) is largest at rho = "
            f"{format_pm(flux.extremum_rho_curve, flux.extremum_rho_curve_err)}, the parabola of Eq. (7) "
            f"puts it at {format_pm(flux.extremum_rho, flux.extremum_rho_err)} (chi2/dof = "
            f"{flux.fit_long.chi2_dof:.3g}: the parabola does not describe the curve), the paper at about "
            f"{flux.paper_extremum_rho:g} with no error stated.")


def eq3_paper(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """Not reproduced: U = dj/drho with the paper's estimator (the slope of the measured j(rho))."""
    sweep = _need(src, "wave_velocity")
    zs = [(float(r["rho0"]), float(r["z_kinetic"])) for r in sweep if r.get("z_kinetic") not in ("", None)]
    held = [r for r, z in zs if abs(z) <= sigma]
    return (f"Eq. (3) with the paper's estimator (U against the slope dj/drho of the measured j(rho)): it holds at "
            f"{len(held)} of {len(zs)} densities (z = " + ", ".join(f"{z:+.1f} at {r:g}" for r, z in zs) + ").")


def finite_size(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """New: the paper's tube (its L, conf/paper.yaml md.length under ``src["paper"]``) against the
    longest tube, regions of about 1 cm."""
    kl = _need(src, "kinetic_limit")
    paper_l = float(src["paper"]["md"]["length"]["value"])
    one = [r for r in kl if abs(float(r["region_size"]) - 1.0) < 0.2]
    longest = max(float(r["L"]) for r in one)
    parts = []
    for rho0 in sorted({float(r["rho0"]) for r in one}):
        by_l = {float(r["L"]): (float(r["U"]), float(r["U_err"])) for r in one if float(r["rho0"]) == rho0}
        if paper_l in by_l and longest in by_l:
            (u, e), (w, f) = by_l[paper_l], by_l[longest]
            z = abs(u - w) / math.hypot(e, f)
            if z > sigma:
                parts.append(f"{format_pm(u, e)} against {format_pm(w, f)} at rho0 = {rho0:g} ({z:.1f} \u03c3)")
    if not parts:
        return (f"The finite-size effect: U in the paper's tube (L = {paper_l:g}) agrees with L = {longest:g} at "
                "every rho0.")
    return (f"The finite-size effect: the paper's tube (L = {paper_l:g} cm) is not a long tube: U = " + "; ".join(parts)
            + f" cm/s (L = {paper_l:g} against L = {longest:g}, regions of about 1 cm).")


def transition(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """New: the jump of the homogeneous flux J(rho0) between two branches (eq3_across_runs.json)."""
    eq3 = _need(src, "eq3_across_runs")
    t = eq3["transition"]
    branch = ", ".join(f"{k}: {v}" for k, v in t["paper_scene_branch"].items())
    return (f"A transition between flow branches: the homogeneous flux J = rho0 v_mean jumps from "
            f"{format_pm(t['J_low'], t['J_low_err'])} at rho0 = {t['rho0_low']:g} to "
            f"{format_pm(t['J_high'], t['J_high_err'])} at {t['rho0_high']:g} (cm^-1 s^-1); "
            + ("both branches are found at the same density (bistable)" if t["bistable"]
               else "no density shows both branches") + f"; the paper's scene sits on (rho0: branch) {branch}.")


def eq3_runs(_rows: list[Row], src: dict[str, Any], sigma: float) -> str:
    """New: U = dJ/drho0 across runs on the fine grid, and the zeros of U and dJ/drho0."""
    eq3 = _need(src, "eq3_across_runs")
    u0, d0 = eq3["U_zero"], eq3["dJ_zero"]
    zero_text = _z_text(u0["value"], u0["error"], d0["value"], d0["error"], eq3["agreement_sigma"])
    return (f"Eq. (3) across runs (U against dJ/drho0 of the homogeneous flux, fine grid): it holds at "
            f"{eq3['n_holds']} of {eq3['n_rows']} densities (|z| <= {eq3['agreement_sigma']:g}); U changes sign at "
            f"rho0 = {format_pm(u0['value'], u0['error'])}, dJ/drho0 at {format_pm(d0['value'], d0['error'])} "
            f"({zero_text}), the paper's U at about {eq3['paper_U_zero']:g}.")


Sentence = Callable[[list[Row], dict[str, Any], float], str]
# head -> (topic, sentence); the topic names a sentence whose output lacks a key
SENTENCES: dict[str, list[tuple[str, Sentence]]] = {
    "reproduced": [("The interface model", interfaces), ("Density waves", waves),
                   ("The flux-density relation", flux_shape)],
    "not reproduced": [("The size of U", scale), ("The zero of U", zero), ("The flux extremum", extremum),
                       ("Eq. (3) with the paper's estimator", eq3_paper)],
    "new": [("The finite-size effect", finite_size), ("The transition between flow branches", transition),
            ("Eq. (3) across runs", eq3_runs)],
}


def load_sources(sources: dict[str, str], root: Path) -> dict[str, Any]:
    """The summary's outputs by name: a JSON file as its content, a CSV file as its rows (dicts);
    a missing file is left out (its sentences say so)."""
    out: dict[str, Any] = {}
    for name, rel in sources.items():
        path = root / rel
        if not path.is_file():
            continue
        if path.suffix == ".csv":
            with path.open(newline="") as fh:
                out[name] = list(csv.DictReader(fh))
        else:
            out[name] = json.loads(path.read_text())
    return out


def sentences(rows: list[Row], src: dict[str, Any], sigma: float, files: dict[str, str] | None = None,
              paper: dict[str, Any] | None = None) -> dict[str, list[str]]:
    """Every sentence under its head; a sentence whose output is missing (``files``: its path by
    name) or lacks a key says so. ``paper``: the paper's numbers (conf/paper.yaml) the sentences
    compare with, given to each as ``src["paper"]``."""
    files = files or {}
    src = {**src, "paper": paper or {}}
    out: dict[str, list[str]] = {}
    for head, items in SENTENCES.items():
        out[head] = []
        for topic, f in items:
            try:
                out[head].append(f(rows, src, sigma))
            except NotProduced as exc:
                out[head].append(f"{topic}: {files.get(str(exc), str(exc))} not produced (run its stage).")
            except (KeyError, TypeError, IndexError) as exc:
                out[head].append(f"{topic}: the output lacks {exc}.")
            except ValueError as exc:  # an output its type cannot read (the message names the key)
                out[head].append(f"{topic}: {exc}.")
    return out


def markdown(rows: list[Row], said: dict[str, list[str]]) -> str:
    """The summary section: the tally, then the sentences under their heads."""
    lines = ["## Summary", "", tally(rows), ""]
    for head in HEADS:
        lines += [f"**{head.capitalize()}.**", ""] + [f"- {s}" for s in said[head]] + [""]
    return "\n".join(lines)
