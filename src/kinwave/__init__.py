"""kinwave: a reproducible replication of J. Lee & M. Leibig, "Density waves in granular
flow: a kinetic wave approach", J. Phys. I France 4, 507 (1994).

Units are CGS throughout, as in the paper. The parts of the paper are subpackages:
``md`` (Eqs. (1a)-(1b)), ``analysis`` (Figs. 1-2, Eq. (3)), ``continuum`` (Eqs. (4)-(7)),
``interfaces`` (Figs. 3-4), ``studies`` (what crosses them); ``render``, ``io`` and ``pipeline``
know no physics. ``docs/equations.md`` maps each equation to its function and test.
"""

__version__ = "0.1.0"
