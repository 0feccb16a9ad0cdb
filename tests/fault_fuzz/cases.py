"""The bad inputs the harness tries: (overrides or a damaged file, what the message must name)."""

from __future__ import annotations

# (overrides, what the message must name). Each override is one bad value on the small scene.
MD_RUN_CASES: list[tuple[list[str], str]] = [
    (["duration=abc"], "'duration'"), (["duration=nan"], "'duration'"), (["duration=inf"], "'duration'"),
    (["duration=1e400"], "'duration'"), (["duration=-1"], "'duration'"), (["duration=0"], "'duration'"),
    (["duration=true"], "'duration'"), (["duration=1e-3"], "'duration'"), (["duration=0.00012345"], "'duration'"),
    (["dt=0"], "'dt'"), (["dt=-5e-5"], "'dt'"), (["dt=nan"], "'dt'"), (["dt=abc"], "'dt'"),
    (["dt=3e-5"], "'sample_interval'"), (["dt=1"], "'sample_interval'"),
    (["sample_interval=0"], "'sample_interval'"), (["sample_interval=-1"], "'sample_interval'"),
    (["sample_interval=1.2345e-4"], "'sample_interval'"), (["sample_interval=abc"], "'sample_interval'"),
    (["sample_interval=false"], "'sample_interval'"),
    (["checkpoint_interval=0"], "'checkpoint_interval'"), (["checkpoint_interval=0.0123"], "'checkpoint_interval'"),
    (["checkpoint_interval=nan"], "'checkpoint_interval'"), (["checkpoint_interval=-2"], "'checkpoint_interval'"),
    (["seed=-1"], "'seed'"), (["seed=1.5"], "'seed'"), (["seed=abc"], "'seed'"), (["seed=true"], "'seed'"),
    (["seed=2.0"], "'seed'"),
    (["rho0=0"], "'rho0'"), (["rho0=-3"], "'rho0'"), (["rho0=nan"], "'rho0'"), (["rho0=100"], "'rho0'"),
    (["rho0=abc"], "'rho0'"), (["rho0=0.01"], "'rho0'"), (["rho0=true"], "'rho0'"),
    (["integrator=rk4"], "'integrator'"), (["integrator=1"], "'integrator'"), (["integrator=VERLET"], "'integrator'"),
    (["tube.width=0"], "'tube.width'"), (["tube.width=0.1"], "tube.width"), (["tube.width=abc"], "'tube.width'"),
    (["tube.length=0.3"], "tube.length"), (["tube.length=inf"], "'tube.length'"), (["tube.length=-3"], "'tube.length'"),
    (["tube.gravity=-981"], "'tube.gravity'"), (["tube.gravity=abc"], "'tube.gravity'"),
    (["tube.gravity=nan"], "'tube.gravity'"),
    (["grains.radius=0"], "'grains.radius'"), (["grains.radius=nan"], "'grains.radius'"),
    (["grains.radius=0.6"], "tube.width"),
    (["grains.mass=0"], "'grains.mass'"), (["grains.mass=-1"], "'grains.mass'"), (["grains.mass=true"], "'grains.mass'"),
    (["grains.k_n=0"], "'grains.k_n'"), (["grains.k_n=inf"], "'grains.k_n'"),
    (["grains.gamma_n=-1"], "'grains.gamma_n'"), (["grains.gamma_s=nan"], "'grains.gamma_s'"),
    (["init.velocity_scale=-1"], "'init.velocity_scale'"), (["init.velocity_scale=inf"], "'init.velocity_scale'"),
    (["init.jitter=2"], "'init.jitter'"), (["init.jitter=abc"], "'init.jitter'"),
    (["engine.skin=0"], "'engine.skin'"), (["engine.skin=1"], "'engine.skin'"),
    (["engine.max_overlap=1.5"], "'engine.max_overlap'"), (["engine.max_overlap=0"], "'engine.max_overlap'"),
    (["engine.max_step=0"], "'engine.max_step'"), (["engine.max_step=3"], "'engine.max_step'"),
    (["progress=maybe"], "'progress'"), (["progress=1"], "'progress'"),
    (["out_dir="], "'out_dir'"),
    (["tube.length=1e7"], "of memory"), (["duration=1e7"], "of disk"),
    (["durration=1"], "durration"), (["grains.colour=red"], "grains.colour"),
    (["seed=99999999999999999999"], "'seed'"), (["seed=9223372036854775808"], "'seed'"),
    (["dt=2.5e-4", "sample_interval=5e-3"], "warning: config key 'dt'"),   # runs, warned: 3.5 steps a contact
]

# Blow-ups: the cause the guard must name (the engine run on the small scene).
MD_BLOW_UP_CASES: list[tuple[list[str], str]] = [
    (["tube.gravity=1e9"], "likely cause: tube.gravity"), (["grains.gamma_n=1e9"], "likely cause: the damping grains.gamma_n"),
    (["grains.gamma_n=3e4"], "likely cause: the damping grains.gamma_n"),
    (["grains.gamma_s=1e9"], "likely cause: the damping grains.gamma_s"),
    (["dt=1e-3", "sample_interval=5e-3"], "likely cause: the time step dt = 0.001 s is too large"),
]

INTERFACES_CASES: list[tuple[list[str], str]] = [
    (["slope.t_over_tc=[]"], "'slope.t_over_tc'"), (["march.steps=[]"], "'march.steps'"),
    (["late.t=0.3"], "'late.t'"), (["late.times=[]"], "'late.times'"),
    (["contrast.t_min_log=5", "contrast.t_max_log=2"], "'contrast.t_max_log'"),
    (["seed=99999999999999999999"], "'seed'"), (["n0=0"], "'n0'"), (["slope.t_over_tc=[0.1,-1]"], "'slope.t_over_tc[1]'"),
]

# (overrides, damage of the trajectory or None, what the message must name)
BIN_FIELDS_CASES: list[tuple[list[str], str | None, str]] = [
    (["fields.n_regions=0"], None, "'fields.n_regions'"), (["fields.n_regions=1.5"], None, "'fields.n_regions'"),
    (["fields.n_regions=abc"], None, "'fields.n_regions'"), (["fields.n_regions=-4"], None, "'fields.n_regions'"),
    (["fields.sample_interval=0"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=-1"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=nan"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=0.003"], None, "sample_interval"),
    (["fields.sample_interval=100"], None, "need at least 2"),
    (["fig1.t_end=-1"], None, "'fig1.t_end'"), (["fig1.t_start=5", "fig1.t_end=4"], None, "'fig1.t_end'"),
    (["fig1.t_end=1000"], None, "'fig1.t_end'"), (["fig1.t_start=nan"], None, "'fig1.t_start'"),
    (["fig1.t_start=0.5", "fig1.t_end=0.5001"], None, "fig1.t_start"),
    (["seed=-2"], None, "'seed'"), (["trajectory=/nonexistent/t.h5"], None, "/nonexistent/t.h5"),
    ([], "nan_velocity", "non-finite velocity"), ([], "nan_position", "non-finite position"),
    ([], "inf_velocity", "non-finite velocity"), ([], "truncated", "has changed since it was registered"), ([], "gap", "frames are missing"),
    ([], "zero_frames", "holds 0 frames"), ([], "one_frame", "holds 1 frame"),
    ([], "changed", "has changed since it was registered"), ([], "incomplete", "marked incomplete"),
    ([], "unregistered", "has no catalogue entry"), ([], "empty_file", "has changed since it was registered"),
    ([], "other_scene", "is of another scene"), ([], "box_edges", "its parameters and its box disagree"),
    ([], "no_velocity", "lacks /particles/tube/velocity/value"), ([], "no_box_edges", "lacks /particles/tube/box/edges"),
    ([], "no_position_time", "lacks /particles/tube/position/time"), ([], "frames_differ", "do not agree"),
    ([], "fields_file", "is a fields file"), ([], "damaged_index", "is damaged"),
    (["seed=99999999999999999999"], None, "'seed'"),
]

# (what is given as fields_file, what the message must name)
FLUX_DENSITY_CASES: list[tuple[str, str]] = [
    ("trajectory", "is a trajectory (md_run's output), not a fields file"), ("no_velocity", "lacks /velocity"),
    ("missing", "no such file"), ("short_count", "do not agree"),
]

# The hand-made trajectory's scene (4 discs in 1 x 3 cm), as bin_fields must be told it.
SCENE = ["scene.width=1.0", "scene.length=3.0", f"scene.rho0={4 / 3.0!r}"]
