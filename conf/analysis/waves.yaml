# Wave-velocity measurement shared by the wave stages (kinwave.analysis.waves)
n_blocks: 5            # independent blocks per run (blocks of ~4 s >> the ~0.4 s coherence time of the pattern)
max_lag: 0.4           # s; peak tracking over lags up to 0.4 s (80 samples), i.e. while the pattern is coherent
min_correlation: 0.1   # stop tracking when the peak falls below 0.1 C(0,0): the pattern has dissolved
modes: [1, 2, 3, 4, 5, 6, 7]  # Fourier modes, wavelengths L/m; 7 = the highest below the Nyquist 7.5 of 15 regions
mode_max_lag: 0.1      # s; phase fit over 20 samples: mode 7 at 113 cm/s turns 1.7 rad/sample < pi
