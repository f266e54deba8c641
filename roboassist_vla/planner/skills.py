"""The skill library K: parameter specifications and the symbolic precondition/effect of each skill.

Skills (one grasp skill per object class, shared place/handover, as the experts are organised):

    navigate(target)           p: –                               e: robot_at(target), ¬robot_at(other)
    retreat()                  p: –                               e: robot_at(standby), ¬robot_at(other)
    grasp_<o>(hand, site)      p: robot_at(loc(site)), object_at(o, site), hand_empty(hand)
                               e: holding(hand, o), ¬hand_empty(hand), ¬object_at(o, site), site_free(site)*
    place(object, hand, site)  p: robot_at(loc(site)), holding(hand, o), site_free(site)*
                               e: object_at(o, site), hand_empty(hand), ¬holding(hand, o), ¬site_free(site)*
    handover(object, hand)     p: robot_at(operating_table), holding(hand, o)
                               e: delivered(o), hand_empty(hand), ¬holding(hand, o)
    wait(seconds)              p: –                               e: –

(* only for bounded handover-table slots.)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace

from roboassist_vla.planner.exceptions import InvalidParameter, UnknownSkill
from roboassist_vla.planner.robot_task import ParamValue, RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.vocabulary import (
    HANDS,
    LOCATIONS,
    OBJECTS,
    OPERATING_TABLE,
    SITES,
    STANDBY,
    grasp_skill,
    is_slot,
    site_location,
)
from roboassist_vla.planner.world_state import (
    Effect,
    Literal,
    delivered,
    hand_empty,
    holding,
    object_at,
    robot_at,
    site_free,
)


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One invocation parameter: either a choice among strings or a bounded number."""

    name: str
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None

    def check(self, skill: str, value: object) -> ParamValue:
        if self.choices:
            if not isinstance(value, str) or value not in self.choices:
                raise InvalidParameter(skill, self.name, value, f"must be one of {list(self.choices)}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InvalidParameter(skill, self.name, value, "must be a number")
        if self.minimum is not None and value < self.minimum:
            raise InvalidParameter(skill, self.name, value, f"must be ≥ {self.minimum}")
        if self.maximum is not None and value > self.maximum:
            raise InvalidParameter(skill, self.name, value, f"must be ≤ {self.maximum}")
        return float(value)

    def json_schema(self) -> dict[str, object]:
        if self.choices:
            return {"type": "string", "enum": list(self.choices)}
        schema: dict[str, object] = {"type": "number"}
        if self.minimum is not None:
            schema["minimum"] = self.minimum
        if self.maximum is not None:
            schema["maximum"] = self.maximum
        return schema


Semantics = Callable[[Mapping[str, ParamValue]], tuple[tuple[Literal, ...], Effect]]


@dataclass(frozen=True, slots=True)
class SkillSpec:
    name: str
    description: str
    params: tuple[ParamSpec, ...]
    semantics: Semantics = field(repr=False, compare=False)


def _move_to(target: str) -> Effect:
    return Effect(
        add=frozenset({robot_at(target)}),
        delete=frozenset(robot_at(loc) for loc in LOCATIONS if loc != target),
    )


def _navigate(p: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
    return (), _move_to(str(p["target"]))


def _retreat(_: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
    return (), _move_to(STANDBY)


def _wait(_: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
    return (), Effect()


def _grasp(obj: str) -> Semantics:
    def semantics(p: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
        hand, site = str(p["hand"]), str(p["site"])
        pre = (
            Literal(robot_at(site_location(site))),
            Literal(object_at(obj, site)),
            Literal(hand_empty(hand)),
        )
        add = {holding(hand, obj)} | ({site_free(site)} if is_slot(site) else set())
        return pre, Effect(add=frozenset(add), delete=frozenset({hand_empty(hand), object_at(obj, site)}))

    return semantics


def _place(p: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
    obj, hand, site = str(p["object"]), str(p["hand"]), str(p["site"])
    pre = [Literal(robot_at(site_location(site))), Literal(holding(hand, obj))]
    delete = {holding(hand, obj)}
    if is_slot(site):
        pre.append(Literal(site_free(site)))
        delete.add(site_free(site))
    return tuple(pre), Effect(
        add=frozenset({object_at(obj, site), hand_empty(hand)}), delete=frozenset(delete)
    )


def _handover(p: Mapping[str, ParamValue]) -> tuple[tuple[Literal, ...], Effect]:
    obj, hand = str(p["object"]), str(p["hand"])
    pre = (Literal(robot_at(OPERATING_TABLE)), Literal(holding(hand, obj)))
    return pre, Effect(
        add=frozenset({delivered(obj), hand_empty(hand)}), delete=frozenset({holding(hand, obj)})
    )


@dataclass(frozen=True)
class SkillLibrary:
    """K: the named skills with their parameter specifications and symbolic semantics."""

    skills: tuple[SkillSpec, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_name", {s.name: s for s in self.skills})

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.skills)

    @property
    def hands(self) -> tuple[str, ...]:
        """The hands a skill of K can be given (its ``hand`` parameter's domain; all when none has one)."""
        for s in self.skills:
            for p in s.params:
                if p.name == "hand":
                    return p.choices
        return HANDS

    def spec(self, skill: str) -> SkillSpec:
        try:
            return self._by_name[skill]  # type: ignore[attr-defined]
        except KeyError:
            raise UnknownSkill(skill, self.names) from None

    def check_params(self, skill: str, params: Mapping[str, object]) -> tuple[tuple[str, ParamValue], ...]:
        """Validated, normalised θ in the spec's parameter order; raises on unknown/missing/extra."""
        spec = self.spec(skill)
        expected = {p.name for p in spec.params}
        for name in params:
            if name not in expected:
                raise InvalidParameter(skill, name, params[name], "unexpected parameter")
        out = []
        for p in spec.params:
            if p.name not in params:
                raise InvalidParameter(skill, p.name, None, "missing")
            out.append((p.name, p.check(skill, params[p.name])))
        return tuple(out)

    def instantiate(
        self,
        task_id: str,
        skill: str,
        params: Mapping[str, object],
        requirement_id: str | None = None,
        role: TaskRole = TaskRole.PREPARE,
        requirement_key: tuple[str, ...] = (),
    ) -> RobotTask:
        """A pending task node with p_j and e_j derived from the skill's semantics."""
        theta = self.check_params(skill, params)
        pre, eff = self.spec(skill).semantics(dict(theta))
        return RobotTask(
            task_id, skill, theta, TaskStatus.PENDING, pre, eff, requirement_id, role, requirement_key
        )

    def restricted(self, objects: Iterable[str]) -> SkillLibrary:
        """K narrowed to ``objects``: their grasp skills, and ``object`` parameters over them only.

        What a planning call for some requirements can use: the prompt and the reply schema list
        these skills, so their size follows the requirements planned, not the whole library.
        """
        keep = set(objects)
        out = []
        for s in self.skills:
            if s.name.startswith("grasp_") and s.name.removeprefix("grasp_") not in keep:
                continue
            params = tuple(
                replace(p, choices=tuple(c for c in p.choices if c in keep)) if p.name == "object" else p
                for p in s.params
            )
            if all(p.choices or p.name != "object" for p in params):
                out.append(replace(s, params=params))
        return SkillLibrary(tuple(out))

    def json_schema(self) -> dict[str, object]:
        """JSON schema of a plan reply, generated from K (one alternative per skill)."""
        alternatives = []
        for s in self.skills:
            alternatives.append(
                {
                    "type": "object",
                    "properties": {
                        "skill": {"const": s.name},
                        "params": {
                            "type": "object",
                            "properties": {p.name: p.json_schema() for p in s.params},
                            "required": [p.name for p in s.params],
                            "additionalProperties": False,
                        },
                        "requirement": {"type": ["string", "null"]},
                        "role": {"enum": [r.value for r in TaskRole]},
                    },
                    "required": ["skill", "params", "requirement", "role"],
                    "additionalProperties": False,
                }
            )
        return {
            "type": "object",
            "properties": {
                "tasks": {"type": "array", "items": {"anyOf": alternatives}},
                "blocked": {"type": ["string", "null"]},
            },
            "required": ["tasks"],
            "additionalProperties": False,
        }

    def describe(self) -> list[str]:
        """Compact signatures for prompts, e.g. ``navigate(target∈{sterile_table,…})``.

        Skills whose parameters are identical are listed once as a family (the per-object grasp
        skills become ``grasp_{bottle|…}(hand∈{…}, site∈{…})``), so the fixed part of every prompt
        stays small and token counts reflect what a method regenerates.
        """

        def domain(p: ParamSpec) -> str:
            return (
                f"{p.name}∈{{{','.join(p.choices)}}}" if p.choices else f"{p.name}∈[{p.minimum},{p.maximum}]"
            )

        families: dict[tuple[str, tuple[ParamSpec, ...]], list[str]] = {}
        for s in self.skills:
            prefix = s.name.split("_", 1)[0] + "_" if s.name.startswith("grasp_") else s.name
            families.setdefault((prefix, s.params), []).append(
                s.name[len(prefix) :] if prefix != s.name else ""
            )
        lines = []
        for (prefix, params), suffixes in families.items():
            name = prefix + ("{" + "|".join(suffixes) + "}" if any(suffixes) else "")
            lines.append(f"{name}({', '.join(domain(p) for p in params)})")
        return lines


def default_skill_library(objects: Iterable[str] = OBJECTS, hands: Iterable[str] = HANDS) -> SkillLibrary:
    """The library used by RoboAssist and every baseline (same skills for all methods); ``hands``: the
    hands the robot's manipulation skills can drive (a deployment whose experts use one hand says so)."""
    objs, usable = tuple(objects), tuple(hands)
    if not usable or any(h not in HANDS for h in usable):
        raise ValueError(f"hands={usable!r} must be a non-empty subset of {HANDS}")
    hand = ParamSpec("hand", usable)
    skills = [
        SkillSpec("navigate", "walk the base to a place", (ParamSpec("target", LOCATIONS),), _navigate),
        SkillSpec("retreat", "back off to standby", (), _retreat),
        SkillSpec("wait", "hold still", (ParamSpec("seconds", minimum=0.0, maximum=60.0),), _wait),
        *(
            SkillSpec(
                grasp_skill(o),
                f"grasp the {o.replace('_', ' ')}",
                (hand, ParamSpec("site", SITES)),
                _grasp(o),
            )
            for o in objs
        ),
        SkillSpec(
            "place",
            "put a held object on a site",
            (ParamSpec("object", objs), hand, ParamSpec("site", SITES)),
            _place,
        ),
        SkillSpec(
            "handover", "hand a held object to the surgeon", (ParamSpec("object", objs), hand), _handover
        ),
    ]
    return SkillLibrary(tuple(skills))
