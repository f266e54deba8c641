"""Symbolic world state s_t: robot location, hand contents, object sites, slot occupancy.

The state is a set of ground atoms (closed world: an atom not in the set is false). The atoms are

    robot_at(l)        the robot base is at location l
    holding(h, o)      hand h holds object o
    hand_empty(h)      hand h is free
    object_at(o, s)    object o rests on site s (o is available there)
    site_free(s)       handover slot s is unoccupied (resource availability)
    delivered(o)       object o was handed over to the surgeon

Preconditions are conjunctions of literals over these atoms and effects are STRIPS add/delete
sets, so "the precondition of v_j can be established by the retained prefix" is decided by
progressing s_t through the prefix's expected effects e_1 … e_{j-1} and testing p_j.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from roboassist_vla.planner.exceptions import InvalidWorldState
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, HANDS, LOCATIONS, OBJECTS, SITES

Atom = tuple[str, ...]


def robot_at(location: str) -> Atom:
    return ("robot_at", location)


def holding(hand: str, obj: str) -> Atom:
    return ("holding", hand, obj)


def hand_empty(hand: str) -> Atom:
    return ("hand_empty", hand)


def object_at(obj: str, site: str) -> Atom:
    return ("object_at", obj, site)


def site_free(site: str) -> Atom:
    return ("site_free", site)


def delivered(obj: str) -> Atom:
    return ("delivered", obj)


@dataclass(frozen=True, slots=True)
class Literal:
    """A signed atom: ``positive`` literals must hold, negative ones must not."""

    atom: Atom
    positive: bool = True

    def __str__(self) -> str:
        text = f"{self.atom[0]}({', '.join(self.atom[1:])})"
        return text if self.positive else f"not {text}"


@dataclass(frozen=True, slots=True)
class Effect:
    """STRIPS effect e_j: s' = (s \\ delete) ∪ add."""

    add: frozenset[Atom] = frozenset()
    delete: frozenset[Atom] = frozenset()


@dataclass(frozen=True, slots=True)
class WorldState:
    """Immutable symbolic state; build one with :meth:`from_layout` to get consistency checks."""

    atoms: frozenset[Atom]

    @classmethod
    def from_layout(
        cls,
        robot_location: str | None,
        object_sites: Mapping[str, str],
        held: Mapping[str, str] | None = None,
        delivered_objects: Iterable[str] = (),
    ) -> WorldState:
        """State from a layout; ``robot_location=None`` means the base is between places."""
        held = dict(held or {})
        atoms: set[Atom] = set()
        if robot_location is not None:
            if robot_location not in LOCATIONS:
                raise InvalidWorldState("robot_location", f"{robot_location!r} is not one of {LOCATIONS}")
            atoms.add(robot_at(robot_location))
        for hand in HANDS:
            obj = held.get(hand)
            atoms.add(holding(hand, obj) if obj is not None else hand_empty(hand))
        for hand in held:
            if hand not in HANDS:
                raise InvalidWorldState("held", f"{hand!r} is not one of {HANDS}")
        occupied: dict[str, str] = {}
        for obj, site in object_sites.items():
            if obj not in OBJECTS:
                raise InvalidWorldState("object_sites", f"{obj!r} is not one of {OBJECTS}")
            if site not in SITES:
                raise InvalidWorldState(f"object_sites.{obj}", f"{site!r} is not one of {SITES}")
            if obj in held.values():
                raise InvalidWorldState(f"object_sites.{obj}", "object is both held and on a site")
            if site in HANDOVER_SLOTS:
                if site in occupied:
                    raise InvalidWorldState(
                        f"object_sites.{obj}", f"slot {site} already holds {occupied[site]}"
                    )
                occupied[site] = obj
            atoms.add(object_at(obj, site))
        atoms.update(site_free(s) for s in HANDOVER_SLOTS if s not in occupied)
        atoms.update(delivered(o) for o in delivered_objects)
        return cls(frozenset(atoms))

    def holds(self, literal: Literal) -> bool:
        return (literal.atom in self.atoms) == literal.positive

    def unmet(self, precondition: Iterable[Literal]) -> tuple[Literal, ...]:
        """The literals of ``precondition`` that are false in this state (empty ⇔ p(s) = 1)."""
        return tuple(lit for lit in precondition if not self.holds(lit))

    def apply(self, effect: Effect) -> WorldState:
        return WorldState((self.atoms - effect.delete) | effect.add)

    @property
    def robot_location(self) -> str | None:
        return next((a[1] for a in self.atoms if a[0] == "robot_at"), None)

    def held_by(self, hand: str) -> str | None:
        return next((a[2] for a in self.atoms if a[0] == "holding" and a[1] == hand), None)

    def hand_of(self, obj: str) -> str | None:
        return next((a[1] for a in self.atoms if a[0] == "holding" and a[2] == obj), None)

    def site_of(self, obj: str) -> str | None:
        return next((a[2] for a in self.atoms if a[0] == "object_at" and a[1] == obj), None)

    def free_hands(self) -> tuple[str, ...]:
        return tuple(h for h in HANDS if hand_empty(h) in self.atoms)

    def free_slots(self) -> tuple[str, ...]:
        return tuple(s for s in HANDOVER_SLOTS if site_free(s) in self.atoms)

    def is_delivered(self, obj: str) -> bool:
        return delivered(obj) in self.atoms

    def object_sites(self) -> dict[str, str]:
        return {a[1]: a[2] for a in self.atoms if a[0] == "object_at"}

    def moved(self, obj: str, site: str) -> WorldState:
        """The scene after someone else moved ``obj`` (resting on a site) to ``site`` (checked)."""
        if self.site_of(obj) is None:
            raise InvalidWorldState("object_sites", f"{obj!r} is not on a site")
        sites = self.object_sites() | {obj: site}
        held = {h: o for h in HANDS if (o := self.held_by(h)) is not None}
        gone = [o for o in OBJECTS if self.is_delivered(o)]
        return WorldState.from_layout(self.robot_location, sites, held, gone)

    def to_json(self) -> dict[str, object]:
        """Compact, deterministic description used in planner prompts and logs."""
        return {
            "robot_at": self.robot_location,
            "hands": {h: self.held_by(h) for h in HANDS},
            "objects": {o: s for o in OBJECTS if (s := self.site_of(o)) is not None},
            "free_slots": list(self.free_slots()),
            "delivered": [o for o in OBJECTS if self.is_delivered(o)],
        }
