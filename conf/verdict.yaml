# The one verdict rule of every comparison in kinwave: two numbers agree when their difference is at
# most agreement_sigma times its combined standard error (~95 % two-sided for Gaussian errors: a true
# agreement is called "differs" 1 time in 20). Stages compose this file as `verdict@verdict`.
agreement_sigma: 2.0
