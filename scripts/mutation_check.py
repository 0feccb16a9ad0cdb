"""Mutation check: does the test suite catch small deliberate errors that matter?

Each mutation below is one small error (a file, the exact text to find, its replacement, what it
models) and the few tests that should catch it. The checkout is copied once into a scratch folder
(tracked and untracked files, not ignored ones, and never the checkout itself); each mutation is
applied there alone, its tests run (``pytest -x``), and the file restored. The tests first run on
the unmutated copy: a test that fails there makes every row meaningless, so the check stops.

Outcome of a row: ``caught`` (a test failed), ``survived`` (all passed: a gap in the suite),
``stale`` (the text to find is not in the file, or not exactly once: the code was rewritten and the
mutation must be rewritten too; never counted as caught), ``error`` (the tests could not run:
collection error, time-out). Not part of ``make test`` (it runs the chosen tests once per mutation).

    .venv/bin/python scripts/mutation_check.py                  # every mutation
    .venv/bin/python scripts/mutation_check.py -k gear5 -k skin # those whose id contains a word
    .venv/bin/python scripts/mutation_check.py --out table.md   # default .kinwave/mutation_check.md

Exit status: 0 when every mutation is caught, 1 otherwise.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    id: str
    file: str
    find: str
    replace: str
    tests: tuple[str, ...]
    models: str


M = Mutation
CLOSED = "tests/test_measurement_closed_forms.py"
PARABOLA_EXACT = "test_vertex_slope_and_extremum_of_an_exact_parabola"
PARABOLA_NOISY = "test_vertex_slope_and_extremum_of_a_noisy_quartic_within_their_errors"


def twice(id: str, file: str, find: str, replace: str, closed: str, scene: str, models: str) -> tuple[Mutation, ...]:
    """One mutation as two rows: its closed-form test alone, its reduced-scene test alone (a test
    name of tests/test_measurement_closed_forms.py, or a test file)."""
    def node(test: str) -> tuple[str, ...]:
        return (test,) if test.startswith("tests/") else (f"{CLOSED}::{test}",)
    return (Mutation(f"{id}[closed form]", file, find, replace, node(closed), models),
            Mutation(f"{id}[reduced scene]", file, find, replace, node(scene), models))


# the static dvc.yaml checks (the scratch copy is no git repository, which `dvc check-ignore` needs)
DVC_DATA = ("tests/test_dvc_deps.py::test_deps_cover_the_data_each_stage_reads",
            "tests/test_dvc_deps.py::test_a_stage_missing_a_data_input_is_caught")
MUTATIONS = [
    # --- the neighbour list ---
    M("skin-rebuild-0.75", "src/kinwave/md/engine.py", "half_skin=0.5 * skin", "half_skin=0.75 * skin",
      ("tests/test_md_neighbour_contract.py",), "the list rebuilt when a disc moved 0.75 skin, not skin/2"),
    M("cells-0.9-cutoff", "src/kinwave/md/neighbours.py", "    ncy = int(length / cutoff)",
      "    ncy = int(length / (0.9 * cutoff))", ("tests/test_md_neighbour_contract.py",),
      "cells along the tube 10 % narrower than the cutoff"),
    # --- Gear-5 ---
    M("gear5-c2-x1.02", "src/kinwave/md/integrators.py", "hist[0, i, c] += c2 * corr",
      "hist[0, i, c] += 1.02 * c2 * corr", ("tests/test_md_integrator_reference.py",),
      "Gear-5 corrector coefficient c2 2 % off"),
    M("gear5-c3-x1.02", "src/kinwave/md/integrators.py", "hist[1, i, c] += c3 * corr",
      "hist[1, i, c] += 1.02 * c3 * corr", ("tests/test_md_integrator_reference.py",),
      "Gear-5 corrector coefficient c3 2 % off"),
    # --- the paper's numbers ---
    M("paper-U22.5-103", "conf/paper.yaml", "      - [22.5, 113.0, 4.0]", "      - [22.5, 103.0, 4.0]",
      ("tests/test_paper_config.py",), "U(22.5) retyped 103 instead of the paper's 113"),
    M("paper-dt-value", "conf/paper.yaml", "    value: 5.0e-5         # s", "    value: 5.0e-4         # s",
      ("tests/test_paper_config.py",), "dt (a non-ASCII quote: 5.0 x 10^-5) retyped 5e-4"),
    M("paper-kn-quote", "conf/paper.yaml", 'quote: "k_n = 1.0 × 10^6"', 'quote: "k_n = 1.0 × 10^5"',
      ("tests/test_paper_config.py",), "a non-ASCII quote that is not the paper's words"),
    M("paper-rho-range", "conf/paper.yaml", "    value: 0.8\n", "    value: 0.9\n",
      ("tests/test_paper_config.py",), "the interface densities' upper end retyped"),
    # --- the verdict ---
    M("verdict-sigma-3", "conf/verdict.yaml", "agreement_sigma: 2.0", "agreement_sigma: 3.0",
      ("tests/test_verdict_rule.py",), "the one agreement threshold 3 sigma instead of 2"),
    M("report-z-one-side", "src/kinwave/publish/report.py",
      "combined = math.hypot(error or 0.0, paper_error or 0.0)", "combined = math.hypot(error or 0.0, 0.0)",
      ("tests/test_verdict_rule.py",), "the report's z weighed by our error only"),
    M("report-z-strict", "src/kinwave/publish/report.py", 'word = "agrees" if z <= sigma else "differs"',
      'word = "agrees" if z < sigma else "differs"', ("tests/test_verdict_rule.py",),
      "the verdict's boundary: z = sigma called 'differs'"),
    M("report-precision-ignored", "src/kinwave/publish/report.py",
      "base.paper_error if base.paper_error is not None else precision, tolerance, sigma)",
      "base.paper_error, tolerance, sigma)", ("tests/test_report.py",), "the quoted precision not used for a value without error bar"),
    M("kinetic-z-one-side", "src/kinwave/studies/hydrodynamic_limit.py",
      "z = (u[0] - s[0]) / math.hypot(u[1], s[1])", "z = (u[0] - s[0]) / u[1]",
      ("tests/test_verdict_rule.py",), "the kinetic-limit z weighed by U's error only"),
    M("instrument-lag-off-by-one", "src/kinwave/analysis/kinetic_limit.py",
      "(j[:-lag] * rho[lag:]).sum(), (rho[:-lag] * rho[lag:]).sum(), rho.shape[0]]",
      "(j[:-lag] * rho[lag - 1:-1]).sum(), (rho[:-lag] * rho[lag - 1:-1]).sum(), rho.shape[0]]",
      ("tests/test_instrument_lag.py",), "the instrument rho(t + tau) one frame early"),
    M("instrument-lag-reported", "src/kinwave/studies/hydrodynamic_limit.py", '"iv_lag": lag * dt,',
      '"iv_lag": (lag + 1) * dt,', ("tests/test_instrument_lag.py",),
      "the reported instrument lag not the lag used"),
    M("instrument-lag-used", "src/kinwave/studies/hydrodynamic_limit.py", 'lag=lag, modes=list(waves_cfg["modes"])',
      'lag=lag + 1, modes=list(waves_cfg["modes"])', ("tests/test_instrument_lag.py",),
      "the moments summed with another lag than the one reported"),
    # --- the interface model ---
    M("interface-slope-4n0+1", "src/kinwave/interfaces/theory.py", "(4.0 * n0 + 2.0) / 45.0",
      "(4.0 * n0 + 1.0) / 45.0", ("tests/test_interfaces_theory.py",), "the early slope's finite-N0 term"),
    # --- the pipeline's promises ---
    M("wrapper-writes-final", "src/kinwave/pipeline/outputs.py",
      'tmp = final_p.with_name(f".{final_p.name}.tmp-{os.getpid()}{final_p.suffix}")', "tmp = final_p",
      ("tests/test_stage_wrapper_contract.py",), "a stage writing straight to its final path"),
    M("index-lock-refuses", "src/kinwave/io/kinwave_dir.py",
      'with _flock(root / LOCKS / f"index-{key(index.resolve())}.lock", wait=True):',
      'with _flock(root / LOCKS / f"index-{key(index.resolve())}.lock", wait=False):',
      ("tests/test_kinwave_dir.py",), "a second writer of a catalogue index failing instead of waiting"),
    M("folder-lock-shared", "src/kinwave/io/kinwave_dir.py", 'path = root / LOCKS / f"{key(folder.resolve())}.lock"',
      'path = root / LOCKS / "folders.lock"', ("tests/test_kinwave_dir.py",),
      "one lock for every output folder: two stages on two folders refuse each other"),
    M("dvc-data-dep-lost", "dvc.yaml", "      - src/kinwave/pipeline\n      - data/bin_fields/fields.h5\n      - conf/paper.yaml\n",
      "      - src/kinwave/pipeline\n      - conf/paper.yaml\n",
      DVC_DATA, "flux_density no longer depends on the fields it reads"),
    M("dvc-check-ignores-cmd", "tests/dvc_pipeline.py",
      'values = [a.split("=", 1)[1] for a in _command(stage)[2:] if "=" in a]', "values = []",
      DVC_DATA, "the data-deps check blind to the stage command"),
    # --- single points of failure of the measurement path: each caught by a closed form alone
    # and by a reduced scene alone ---
    *twice("com-velocity-unweighted", "src/kinwave/analysis/fields.py",
           "total = np.where(self.counts > 0, self.velocity * self.counts, 0.0).sum(axis=1)",
           "total = np.where(self.counts > 0, self.velocity, 0.0).sum(axis=1)",
           "test_centre_of_mass_velocity_closed_form", "test_centre_of_mass_velocity_is_the_discs_mean_velocity",
           "region velocities averaged without their counts"),
    *twice("flux-count-times-area", "src/kinwave/analysis/flux.py", "rows.append((c / fields.region_area, v,",
           "rows.append((c * fields.region_area, v,", "test_flux_curve_densities_are_counts_over_the_area_closed_form",
           "test_flux_curve_averages_to_the_mean_density_and_flux", "the density of a count as count x area"),
    *twice("half-binned-unweighted", "src/kinwave/analysis/kinetic_limit.py",
           "np.nan_to_num(np.asarray(velocity, dtype=np.float64)) * c, 0.0)",
           "np.nan_to_num(np.asarray(velocity, dtype=np.float64)), 0.0)",
           "test_from_half_binned_weights_velocities_by_counts_closed_form",
           "test_from_half_binned_flux_sums_the_discs_velocities", "half-region velocities summed without their counts"),
    *twice("parabola-vertex-x1.05", "src/kinwave/analysis/flux.py", "        return self.R / 2\n",
           "        return 1.05 * self.R / 2\n", PARABOLA_EXACT, PARABOLA_NOISY, "the parabola's vertex 5 % off"),
    *twice("curve-extremum-x1.05", "src/kinwave/analysis/flux.py",
           "return rho_min - float(coef[1] / (2 * coef[2])),", "return 1.05 * (rho_min - float(coef[1] / (2 * coef[2]))),",
           PARABOLA_EXACT, PARABOLA_NOISY, "the measured curve's extremum 5 % off"),
    *twice("local-slope-x1.05", "src/kinwave/analysis/flux.py", "return float(coef[1]), float(np.sqrt(cov[1, 1]))",
           "return 1.05 * float(coef[1]), float(np.sqrt(cov[1, 1]))", PARABOLA_EXACT, PARABOLA_NOISY,
           "the local slope dj/drho 5 % off"),
    *twice("sample-interval-x1.05", "src/kinwave/analysis/fields.py", "return float(np.median(np.diff(self.times)))",
           "return 1.05 * float(np.median(np.diff(self.times)))", "test_sample_interval_is_the_spacing_of_the_samples",
           "tests/test_waves.py", "the sample interval of binned fields 5 % off"),
    # --- error estimates ---
    M("local-slope-error-x1.3", "src/kinwave/analysis/flux.py", "return float(coef[1]), float(np.sqrt(cov[1, 1]))",
      "return float(coef[1]), 1.3 * float(np.sqrt(cov[1, 1]))", ("tests/test_error_bars.py",),
      "the local slope's error bar 30 % too wide"),
    M("extremum-error-x1.3", "src/kinwave/analysis/flux.py", "float(np.sqrt(grad @ cov @ grad))",
      "1.3 * float(np.sqrt(grad @ cov @ grad))", ("tests/test_error_bars.py",),
      "the measured extremum's error bar 30 % too wide"),
    M("vertex-error-/3", "src/kinwave/analysis/flux.py", "        return self.R_err / 2\n",
      "        return self.R_err / 3\n", ("tests/test_error_bars.py",), "the parabola vertex's error bar 1/3 too narrow"),
    M("batch-means-error-n", "src/kinwave/analysis/flux.py", "var = np.sum(resid**2) / (n_blocks * (n_blocks - 1))",
      "var = np.sum(resid**2) / (n_blocks * n_blocks)", ("tests/test_error_bars.py",),
      "the batch-means error without its n - 1"),
    M("mean-error-ddof0", "src/kinwave/analysis/waves.py", "v.std(axis=axis, ddof=1) / np.sqrt(n)",
      "v.std(axis=axis, ddof=0) / np.sqrt(n)", ("tests/test_error_bars.py",),
      "the standard error of independent estimates without its n - 1"),
    # --- what the merged work added: the lag scan, Eq. (3) across runs, the summary, the promises ---
    M("lag-scan-off-by-one", "src/kinwave/analysis/kinetic_limit.py",
      "(j[:-lag] * rho[lag:]).sum(), (rho[:-lag] * rho[lag:]).sum()] for lag in lags]",
      "(j[:-lag] * rho[lag - 1:-1]).sum(), (rho[:-lag] * rho[lag - 1:-1]).sum()] for lag in lags]",
      ("tests/test_instrument_lag.py", "tests/test_kinetic_limit.py"), "the lag scan's rho(t + tau) one frame early"),
    M("eq3-slope-x1.05", "src/kinwave/analysis/homogeneous_flux.py",
      "    return Slope(float(w @ fit.J[s.lo:s.hi]),", "    return Slope(1.05 * float(w @ fit.J[s.lo:s.hi]),",
      ("tests/test_eq3_across_runs.py",), "dJ/drho0 of the homogeneous flux 5 % too steep"),
    M("eq3-z-no-covariance", "src/kinwave/analysis/homogeneous_flux.py",
      "- 2.0 * slope.self_weight * cov_UJ", "- 0.0 * slope.self_weight * cov_UJ",
      ("tests/test_eq3_across_runs.py",), "z of Eq. (3) across runs without the U-J covariance"),
    M("eq3-z-no-systematic", "src/kinwave/analysis/homogeneous_flux.py",
      "+ U_sys**2 + slope.systematic**2", "+ slope.systematic**2",
      ("tests/test_eq3_across_runs.py",), "z of Eq. (3) across runs without U's track-length systematic"),
    M("summary-holds-count", "src/kinwave/publish/summary.py",
      "f\"{eq3['n_holds']} of {eq3['n_rows']} densities", "f\"{eq3['n_rows']} of {eq3['n_rows']} densities",
      ("tests/test_report.py",), "the summary's Eq. (3) sentence not read from its output"),
    M("persist-dropped", "dvc.yaml", "      - paper_figures/REPORT.md:\n          cache: false\n          persist: true\n",
      "      - paper_figures/REPORT.md:\n          cache: false\n", ("tests/test_dvc_persist.py::test_every_output_git_tracks_is_persisted_and_no_cached_one",),
      "a committed output DVC would delete before its stage runs"),
    M("scene-check-loose", "src/kinwave/analysis/field_inputs.py",
      "if not math.isclose(float(params[symbol]), float(scene[key]), rel_tol=_SCENE_RTOL)]",
      "if not math.isclose(float(params[symbol]), float(scene[key]), rel_tol=10.0)]",
      ("tests/test_bad_inputs.py",), "a trajectory of another scene binned without a word"),
    M("interface-bytes-halved", "src/kinwave/interfaces/kernel.py", "BYTES_PER_INTERFACE = 8 * REC",
      "BYTES_PER_INTERFACE = 4 * REC", ("tests/test_interfaces_cost.py",),
      "the memory estimate of an interface run half the layout's"),
    M("contact-steps-3", "src/kinwave/md/step_limits.py", "MIN_CONTACT_STEPS = 10", "MIN_CONTACT_STEPS = 3",
      ("tests/test_bad_inputs.py",), "a coarse dt passed without its warning"),
    M("gear5-corrector-3/16", "scripts/gear5_stability.py",
      'CORRECTORS = {"3/20": (3 / 20,', 'CORRECTORS = {"3/20": (3 / 16,',
      ("tests/test_gear5_gas.py",), "the engine's Gear-5 corrector set mistaken for the position-only one"),
]


def scratch_copy(dest: Path) -> None:
    """The checkout's tracked and untracked (not ignored) files, and the paper beside it (../shared)."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    shared = ROOT.parent / "shared"
    if shared.exists():
        (dest.parent / "shared").symlink_to(shared.resolve())


def run_tests(copy: Path, tests: tuple[str, ...], timeout: float) -> tuple[int | None, float, str]:
    env = _env(copy)
    start = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                              cwd=copy, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, time.perf_counter() - start, "time-out"
    lines = proc.stdout.strip().splitlines()
    failed = [ln for ln in lines if ln.startswith(("FAILED", "ERROR"))]
    return proc.returncode, time.perf_counter() - start, (failed or lines[-1:] or [""])[0]


def _env(copy: Path) -> dict[str, str]:
    """The checkout's venv, importing kinwave from the scratch copy (before the editable install)."""
    env = dict(os.environ, PYTHONPATH=str(copy / "src"), MPLBACKEND="Agg", PYTHONHASHSEED="0",
               PATH=f"{ROOT / '.venv' / 'bin'}:{os.environ.get('PATH', '')}")
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-k", action="append", default=[], help="only mutations whose id contains this (repeatable)")
    ap.add_argument("--out", type=Path, default=ROOT / ".kinwave" / "mutation_check.md")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per mutation's tests")
    args = ap.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.k or any(k in m.id for k in args.k)]
    rows = []
    with tempfile.TemporaryDirectory(prefix="kinwave-mutation-") as tmp:
        copy = Path(tmp) / "checkout"
        copy.mkdir()
        scratch_copy(copy)
        where = subprocess.run([sys.executable, "-c", "import kinwave; print(kinwave.__file__)"], cwd=copy,
                               env=_env(copy), capture_output=True, text=True, check=True).stdout.strip()
        if not Path(where).resolve().is_relative_to(copy.resolve()):
            print(f"kinwave imports from {where}, not from the scratch copy", file=sys.stderr)
            return 2
        baseline = sorted({t for m in chosen for t in m.tests})
        rc, secs, msg = run_tests(copy, tuple(baseline), args.timeout * 2)
        print(f"baseline ({len(baseline)} test selections): rc={rc} in {secs:.0f} s {msg}", flush=True)
        if rc != 0:
            print("the tests fail on the unmutated copy: fix them first", file=sys.stderr)
            return 2
        for m in chosen:
            path = copy / m.file
            original = path.read_text(encoding="utf-8")
            count = original.count(m.find)
            if count != 1:
                rows.append((m, "stale", 0.0, f"find-text found {count} times"))
            else:
                path.write_text(original.replace(m.find, m.replace), encoding="utf-8")
                try:
                    rc, secs, msg = run_tests(copy, m.tests, args.timeout)
                finally:
                    path.write_text(original, encoding="utf-8")
                outcome = {0: "survived", 1: "caught"}.get(rc, "error")  # type: ignore[arg-type]
                rows.append((m, outcome, secs, msg))
            print(f"{rows[-1][1]:9s} {m.id} ({rows[-1][2]:.0f} s) {rows[-1][3]}", flush=True)
    lines = ["| mutation | file | models | tests | outcome | s | first failure |", "|---|---|---|---|---|---|---|"]
    for m, outcome, secs, msg in rows:
        lines.append(f"| {m.id} | {m.file} | {m.models} | {', '.join(m.tests)} | {outcome} | {secs:.0f} | "
                     f"{msg.replace('|', '/')[:140]} |")
    counts = {k: sum(r[1] == k for r in rows) for k in ("caught", "survived", "stale", "error")}
    lines += ["", ", ".join(f"{v} {k}" for k, v in counts.items()) + f" of {len(rows)}"]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0 if counts["caught"] == len(rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
