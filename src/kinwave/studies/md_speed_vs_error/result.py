"""What the study returns, as types that own their JSON: :class:`SpeedVsError` (everything the
inputs determine, the stage's tracked JSON) and :class:`Timings` (the measured costs, which vary
from run to run, the untracked timings file). Readers parse the files here and nowhere else."""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

_T = TypeVar("_T", bound="_JsonRecord")


class _JsonRecord:
    """A dataclass written as one JSON object whose keys are its fields, in their order."""

    def to_json(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]

    @classmethod
    def from_json(cls: type[_T], obj: dict[str, Any]) -> _T:
        """The record from its JSON object; an object with other keys is not this record."""
        names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
        missing, extra = sorted(set(names) - set(obj)), sorted(set(obj) - set(names))
        if missing or extra:
            raise ValueError(f"not a {cls.__name__} JSON object: missing keys {missing}, unknown keys {extra}")
        return cls(**{n: obj[n] for n in names})


@dataclasses.dataclass(frozen=True)
class SpeedVsError(_JsonRecord):
    """The result of :func:`kinwave.studies.md_speed_vs_error.study.study`: the scene, the
    stability limits, the three error measures ((a) ``trajectory`` after the chaos horizon,
    (b) ``energy`` balances, (c) ``observables`` with their dt-bias fits and verdicts), the model
    cost of each setting, the recommendation per scene and the verdict on the current config.
    Each section is the JSON object the stage writes (settings keyed ``integrator@dt``)."""

    scene: dict[str, Any]
    stability: dict[str, dict[str, Any]]
    divergence: dict[str, Any]
    horizon_s: float
    amplification: float
    trajectory: dict[str, dict[str, Any]]
    trajectory_order: dict[str, float]
    energy: dict[str, dict[str, Any]]
    energy_order: dict[str, float]
    observables: dict[str, Any]
    cost: dict[str, Any]
    recommendation: dict[str, Any]
    current_config: dict[str, Any]

    @property
    def bias_rows(self) -> dict[str, dict[str, Any]]:
        """The fitted settings' rows (bias per observable, worst bias over sigma_stat, verdict), by key."""
        return self.observables["bias"]["settings"]

    @property
    def recommended_key(self) -> str | None:
        """The key of the setting recommended for the paper scene, None if no setting passes."""
        rec = self.recommendation["paper_scene"]
        return None if rec is None else rec["key"]

    @property
    def model_cost(self) -> dict[str, float]:
        """The cost model's value (``cost.unit``) of each measured setting, by key."""
        return self.cost["settings"]


@dataclasses.dataclass(frozen=True)
class Timings(_JsonRecord):
    """The measured costs of a run of the study: CPU and wall seconds per simulated second of each
    setting (medians of interleaved repeats), the per-step cost ratio they imply against the cost
    model's, whether the model ranks the settings as measured, and each phase's seconds."""

    note: str
    cost: dict[str, dict[str, float]]
    step_cost_measured: dict[str, float | None]
    step_cost_model: dict[str, float]
    model_ranks_as_measured: bool
    phase_seconds: dict[str, float]

    @property
    def cpu_cost(self) -> dict[str, float]:
        """Measured CPU seconds per simulated second of each setting, by key."""
        return {k: c["cpu_s_per_simulated_s"] for k, c in self.cost.items()}


@dataclasses.dataclass(frozen=True)
class StudyRun:
    """One run of the study: its result and what it measured of its own cost."""

    result: SpeedVsError
    timings: Timings
