# Field binning shared by the analysis stages (kinwave.analysis.fields): the paper's regions and
# sampling (conf/paper.yaml: "we divide the tube into 15 vertical regions of equal length",
# "measured at every 5 ms"). A config that composes this file composes conf/paper.yaml as `paper`.
n_regions: ref:paper.fields.n_regions.value
sample_interval: ref:paper.fields.sample_interval.value   # s, a whole multiple of the trajectory frames
