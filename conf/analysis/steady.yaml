# Steady-state criterion shared by the analysis stages (kinwave.analysis.steady): a Geweke-type test of the
# centre-of-mass velocity, its first 0.5 s vs the last half of the record kept.
min_remaining: 5.0     # s of steady data required after t_s, else SteadyStateNotReached (no transient averaged)
step: 0.25             # s, grid of candidate starts t_s (the resolution of the detected time)
probe: 0.5             # s compared at the start of what is kept (= the paper's 10^4 steps of 5e-5 s) ...
last_fraction: 0.5     # ... against the last half of the record
n_batches: 5           # batch means of the last half: batches of >= 1 s >> V's ~0.1-0.5 s correlation time
z_max: 3.0             # |z| <= 3: a 3-sigma test (0.3 % false alarms for a truly steady record)
