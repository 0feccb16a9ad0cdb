"""Statistics of the kinwave-vs-LAMMPS physics cross-check (used by ``scripts/compare_lammps.py``).

Both engines run the paper scene (text after Eqs. (1a)-(1b): W = 1, L = 15, rho0 = 25) from the same
seeded initial states; each run's fields are measured as in the paper (15 regions of 1 cm^2, density =
count per region, j(rho) = rho <v_y | rho>, :mod:`kinwave.analysis.flux`) after a common transient. Records of
several seeds are pooled by concatenation: with ``blocks_per_seed`` batches in each equally long
record, every batch-means block lies inside one run, so independent seeds simply add blocks.
Agreement is judged by z = (a - b) / sqrt(err_a^2 + err_b^2), per density value and for the mean
velocity, and chi^2 = sum z^2 over the density values both engines sampled well.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from kinwave.analysis.fields import Fields
from kinwave.analysis.flux import FluxCurve, batch_means_ratio


def pool(records: list[Fields]) -> Fields:
    """Concatenate equally long field records (one per seed) into one, times laid end to end."""
    if not records:
        raise ValueError("pool needs at least one record")
    lengths = {len(r.times) for r in records}
    if len(lengths) != 1:
        raise ValueError(f"records must be equally long (batch blocks must not straddle runs), got {lengths}")
    first = records[0]
    if any((r.length, r.width, r.n_regions) != (first.length, first.width, first.n_regions) for r in records):
        raise ValueError("records must share the tube (length, width) and the number of regions")
    span = np.arange(len(records))[:, None] * (first.times[-1] - first.times[0] + first.sample_interval)
    times = (np.stack([r.times - r.times[0] for r in records]) + span).ravel()
    return Fields(times, np.concatenate([r.counts for r in records]),
                  np.concatenate([r.velocity for r in records]), first.length, first.width)


def mean_velocity(fields: Fields, *, n_blocks: int) -> tuple[float, float]:
    """Mean v_y of all particles over the record, <sum v / N>, and its batch-means error (cm/s)."""
    counts = fields.counts.sum(axis=1)
    sums = np.nansum(fields.velocity * fields.counts, axis=1)
    return batch_means_ratio(sums, counts, n_blocks)


@dataclass(frozen=True)
class Agreement:
    """Per-density z scores of j(rho) and their chi^2 (dof = number of densities compared)."""

    rho: np.ndarray
    z: np.ndarray
    chi2: float
    dof: int

    @property
    def p_value(self) -> float:
        """Probability of a chi^2 this large if both engines sample the same j(rho)."""
        return float(special.chdtrc(self.dof, self.chi2))  # chi2 survival function if self.dof else float("nan")

    def as_dict(self) -> dict[str, object]:
        return {"rho": self.rho.tolist(), "z": self.z.tolist(), "chi2": self.chi2, "dof": self.dof,
                "p_value": self.p_value, "max_abs_z": float(np.max(np.abs(self.z))) if self.dof else None}


def z_score(a: float, a_err: float, b: float, b_err: float) -> float:
    """(a - b) in units of their combined standard error."""
    return float((a - b) / np.hypot(a_err, b_err))


def curve_agreement(a: FluxCurve, b: FluxCurve, *, min_samples: int) -> Agreement:
    """Compare j(rho) of two curves at the densities each sampled at least ``min_samples`` times."""
    common, ia, ib = np.intersect1d(a.rho, b.rho, return_indices=True)
    use = (a.n[ia] >= min_samples) & (b.n[ib] >= min_samples) & (a.j_err[ia] > 0) & (b.j_err[ib] > 0)
    ia, ib = ia[use], ib[use]
    z = (a.j[ia] - b.j[ib]) / np.hypot(a.j_err[ia], b.j_err[ib])
    return Agreement(common[use], z, float(np.sum(z**2)), int(use.sum()))
