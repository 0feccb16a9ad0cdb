"""Speed against error of the MD integrators on the paper's scene.

The paper (text after Eqs. (1a)-(1b)) integrates Eqs. (1a)-(1b) by a fifth-order predictor-corrector
at dt = 5e-5 s; the engine offers that (``gear5``) and velocity Verlet (``verlet``). Each setting
(integrator, dt; :mod:`.setting`) is measured three ways against a reference run at a much smaller
step (the runs: :mod:`.measurements`):

(a) **trajectory deviation**: RMS distance of the discs from the reference's after a horizon short
    enough that chaos has not yet amplified the truncation error by more than a stated factor;
    the horizon follows from the measured divergence rate of two reference runs started a tiny
    distance apart (:mod:`.chaos`);
(b) **energy balance**: over a short interval sampled at every step, kinetic + Hertz elastic
    energy change plus the potential-energy change in gravity minus the work of the damping forces
    should vanish (:mod:`kinwave.md.energy`); its residual is given relative to the dissipated energy;
(c) **observables**: the steady mean velocity and the flux-density curve j(rho) (Fig. 2, via
    :mod:`kinwave.analysis.flux`) of steady runs, with their batch-means errors (:mod:`.observables`);
    a setting has several independent runs (warm states of different seeds), pooled by
    :func:`kinwave.analysis.dt_bias.combine`. Their dependence on dt is fitted as
    O(dt) = O_0 + C_integrator dt^p (:func:`kinwave.analysis.dt_bias.fit_dt_bias`), so
    the bias of a setting is measured against the dt -> 0 limit (the reference's own bias
    included), and compared with the statistical error the scene's production run has (:mod:`.bias`).

Settings are ranked by a cost model and limited by a stability scan (:mod:`.cost`); the rule that
picks the recommended setting per scene is :func:`.recommendation.recommendation`.
:func:`.study.study` runs the whole measurement on one :class:`kinwave.md.scene.Scene` and returns a
:class:`.result.StudyRun` (the result and the measured timings, each with ``to_json``/``from_json``);
the stage ``stages/md_speed_vs_error.py`` only reads its config and writes them.
"""
