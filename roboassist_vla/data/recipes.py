"""Dataset recipes: a YAML file naming every skill dataset of a corpus and how to record it.

    description: what the corpus is for            # optional
    defaults:                                       # optional; any recording field below
      width: 96
      cameras: [global, head, wrist]
    datasets:
      - {skill: grasp, objects: all, episodes: 200, seed: 0}     # one dataset per object class
      - {skill: place, object: gauze, episodes: 200, seed: 0}
      - {skill: handover, episodes: 200, seed: 0, max_steps: 300}

Recording fields (defaults, and per dataset entry, which override them): the fields of
:class:`~roboassist_vla.data.collection.RecordConfig` except ``root``, ``resume`` and ``progress``
(given on the command line): ``skill, object, source, episodes, seed, fps, cameras, width, height,
keep_failures, max_steps``. A grasp entry may list ``objects`` (or ``all``) instead of one ``object``.
An unknown or ill-typed field is a one-line :class:`RecipeError` naming it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import yaml

from roboassist_vla.data.collection import RecordConfig, validate
from roboassist_vla.data.exceptions import DataError
from roboassist_vla.sim.exceptions import ConfigError

# Recording fields a recipe may set, with their YAML types (None: the field may be null).
FIELD_TYPES: dict[str, tuple[type | None, ...]] = {
    "skill": (str,), "object": (str, None), "source": (str,), "episodes": (int,), "seed": (int,),
    "fps": (int,), "cameras": (list,), "width": (int,), "height": (int,), "keep_failures": (bool,),
    "max_steps": (int, None),
}  # fmt: skip
TOP_LEVEL = ("description", "defaults", "datasets")
ALL_OBJECTS = "all"


class RecipeError(DataError):
    """A recipe that cannot be read; the message names the file and the field."""

    def __init__(self, path: Path, field: str, problem: str) -> None:
        self.field = field
        super().__init__(f"recipe {path}: {field}: {problem}")


@dataclasses.dataclass(frozen=True)
class Recipe:
    """A parsed recipe: one :class:`RecordConfig` per dataset, in file order (``root`` unset)."""

    path: Path
    description: str
    datasets: tuple[RecordConfig, ...]


def _type_name(types: tuple[type | None, ...]) -> str:
    return " or ".join("null" if t is None else t.__name__ for t in types)


def _check_fields(path: Path, where: str, fields: dict[str, Any], extra: tuple[str, ...] = ()) -> None:
    for key, value in fields.items():
        name = f"{where}.{key}"
        if key in extra:
            continue
        if key not in FIELD_TYPES:
            raise RecipeError(path, name, f"unknown field; expected one of {[*FIELD_TYPES, *extra]}")
        types = FIELD_TYPES[key]
        ok = (value is None and None in types) or any(
            t is not None and isinstance(value, t) and not (t is int and isinstance(value, bool))
            for t in types
        )
        if not ok:
            raise RecipeError(path, name, f"{value!r} is not {_type_name(types)}")


def _objects(path: Path, where: str, value: Any) -> list[str]:
    from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

    if value == ALL_OBJECTS:
        return list(OBJECT_CLASS_NAMES)
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise RecipeError(path, f"{where}.objects", f"{value!r} is not a list of object classes or 'all'")
    return value


def load_recipe(path: Path | str) -> Recipe:
    """Read and validate a recipe (every dataset's config is validated before anything records)."""
    path = Path(path)
    if not path.is_file():
        raise RecipeError(path, "path", "no such file")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise RecipeError(path, "yaml", str(err).splitlines()[0]) from None
    if not isinstance(doc, dict):
        raise RecipeError(path, "document", "expected a mapping with a 'datasets' list")
    for key in doc:
        if key not in TOP_LEVEL:
            raise RecipeError(path, str(key), f"unknown field; expected one of {list(TOP_LEVEL)}")
    defaults = doc.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise RecipeError(path, "defaults", "expected a mapping of recording fields")
    _check_fields(path, "defaults", defaults)
    entries = doc.get("datasets")
    if not isinstance(entries, list) or not entries:
        raise RecipeError(path, "datasets", "expected a non-empty list of datasets")
    configs: list[RecordConfig] = []
    seen: dict[tuple[str, str | None], str] = {}
    for i, entry in enumerate(entries):
        where = f"datasets[{i}]"
        if not isinstance(entry, dict):
            raise RecipeError(path, where, "expected a mapping of recording fields")
        _check_fields(path, where, entry, extra=("objects",))
        fields = {**defaults, **entry}
        if "objects" in fields and "object" in entry:
            raise RecipeError(path, f"{where}.objects", "give either 'object' or 'objects', not both")
        if "objects" in fields:
            objects = _objects(path, where, fields.pop("objects"))
        else:
            objects = [fields.get("object")]
        for obj in objects:
            cfg = RecordConfig(**{**fields, "object": obj}, progress=True)
            try:
                validate(cfg, prefix=f"{where}.")
            except ConfigError as err:
                raise RecipeError(path, err.field, str(err)[len(err.field) + 1 :]) from None
            key = (cfg.skill, cfg.object)
            if key in seen:
                raise RecipeError(path, where, f"records {key} again (first in {seen[key]})")
            seen[key] = where
            configs.append(cfg)
    return Recipe(path, str(doc.get("description", "")), tuple(configs))
