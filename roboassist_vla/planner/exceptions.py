"""Typed planner errors. Each message names the field or thing that was wrong."""

from __future__ import annotations

from collections.abc import Iterable


class PlannerError(Exception):
    """Base class of every error raised by :mod:`roboassist_vla.planner`."""


class UnknownSkill(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A task names a skill that is not in the skill library K."""

    def __init__(self, skill: str, known: Iterable[str]) -> None:
        self.skill = skill
        self.known = tuple(sorted(known))
        super().__init__(f"unknown skill {skill!r}; the skill library has: {', '.join(self.known)}")


class InvalidParameter(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A task parameter θ_j is missing, unexpected or outside its allowed values."""

    def __init__(self, skill: str, parameter: str, value: object, reason: str) -> None:
        self.skill = skill
        self.parameter = parameter
        self.value = value
        super().__init__(f"skill {skill!r}: parameter {parameter!r}={value!r} is invalid: {reason}")


class InvalidPlanJSON(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A planner reply is not the JSON object the plan schema asks for."""

    def __init__(self, field: str, reason: str, raw: str = "") -> None:
        self.field = field
        self.raw = raw
        super().__init__(f"plan JSON field {field!r}: {reason}")


class PlanValidationError(PlannerError):
    """A parsed plan violates a precondition, the request order, or the gating rules."""

    def __init__(self, task_index: int | None, field: str, reason: str) -> None:
        self.task_index = task_index
        self.field = field
        where = "plan" if task_index is None else f"task #{task_index}"
        super().__init__(f"{where}, field {field!r}: {reason}")


class RejoinError(PlanValidationError):
    """A regenerated window leaves a state in which the kept tail cannot run (widen the window)."""


class BackendFailure(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A planner backend gave no valid plan within its bounded number of attempts."""

    def __init__(
        self,
        backend: str,
        attempts: int,
        errors: Iterable[str],
        input_tokens: int = 0,
        output_tokens: int = 0,
    ) -> None:
        self.backend = backend
        self.attempts = attempts
        self.errors = tuple(errors)
        #: Tokens spent on the failed attempts (they count toward post-update tokens).
        self.input_tokens = input_tokens
        self.output_tokens = output_tokens
        detail = "; ".join(f"attempt {i + 1}: {e}" for i, e in enumerate(self.errors))
        super().__init__(f"{backend} planner failed after {attempts} attempt(s): {detail}")


class WorkflowFileError(PlannerError):
    """The workflow knowledge file is malformed; ``field`` is a dotted path into it."""

    def __init__(self, source: str, field: str, reason: str) -> None:
        self.source = source
        self.field = field
        super().__init__(f"{source}: field {field!r}: {reason}")


class UnknownHumanNode(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A gate or an evidence record names a human-process node that does not exist."""

    def __init__(self, node_id: str, known: Iterable[str]) -> None:
        self.node_id = node_id
        super().__init__(f"unknown human-process node {node_id!r}; known: {', '.join(sorted(known))}")


class InvalidTransition(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A robot task status σ_j change that the life cycle does not allow."""

    def __init__(self, task_id: str, current: str, requested: str) -> None:
        self.task_id = task_id
        super().__init__(f"task {task_id!r}: status {current!r} cannot become {requested!r}")


class InvalidWorldState(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """A symbolic world state that is physically inconsistent (two places for one object, ...)."""

    def __init__(self, field: str, reason: str) -> None:
        self.field = field
        super().__init__(f"world state field {field!r}: {reason}")


class UnknownTask(PlannerError):  # noqa: N818 (mink-style names: the class says what is wrong)
    """Executor feedback names a task id that is not in the robot task track."""

    def __init__(self, task_id: str) -> None:
        self.task_id = task_id
        super().__init__(f"unknown robot task id {task_id!r}")


class CalibrationFileError(PlannerError):
    """A skill calibration file is missing or malformed; ``field`` is a dotted path into it."""

    def __init__(self, source: str, field: str, reason: str) -> None:
        self.source = source
        self.field = field
        super().__init__(f"calibration file {source}: field {field!r}: {reason}")
