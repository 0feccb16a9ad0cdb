# Field binning shared by the analysis stages (kinwave.analysis.fields)
n_regions: 15           # paper: "we divide the tube into 15 vertical regions of equal length"
sample_interval: 5.0e-3 # s; paper: fields "measured at every 5 ms" (a whole multiple of the trajectory frames)
