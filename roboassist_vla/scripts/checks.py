"""Checks every verb runs on its command line before any work: flags, config files, paths.

A bad path or config file found after minutes of simulation costs the minutes and, for a recording,
leaves a half-made dataset; so the verbs call these first, and each failure is one line naming the
flag (:mod:`roboassist_vla.errors`). Paths are probed, not guessed: an output folder is writable
when a temporary folder can be made in its nearest existing ancestor.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import draccus
import yaml

from roboassist_vla.errors import ConfigFileError, PathFieldError, UsageError, is_project_error

CONFIG_FLAG = "config_path"
# Flags whose value is a path by the project's naming convention (the last part of a dotted name).
_PATH_NAMES = ("root", "output", "recipe", "checkpoint")
_PATH_SUFFIXES = ("_root", "_dir", "_path", "_file")


def flag_values(args: Sequence[str]) -> list[tuple[str, str]]:
    """``(name, value)`` of every ``--name=value`` and ``--name value`` in ``args`` (name without --)."""
    pairs = []
    for i, arg in enumerate(args):
        if not arg.startswith("--") or arg in ("--help",):
            continue
        name, sep, value = arg[2:].partition("=")
        if not sep:
            following = args[i + 1] if i + 1 < len(args) else None
            if following is None or following.startswith("--"):
                continue
            value = following
        pairs.append((name, value))
    return pairs


def is_path_flag(name: str) -> bool:
    last = name.rsplit(".", 1)[-1]
    return last in _PATH_NAMES or last.endswith(_PATH_SUFFIXES)


def check_command_line(args: Sequence[str]) -> None:
    """What every verb refuses before it parses: empty path flags, a bad ``--config_path`` file,
    an ``--output_dir`` that cannot be written."""
    for name, value in flag_values(args):
        if value.startswith("--"):
            # argparse reads a value starting with "--" as the next option (draccus then fails inside).
            raise UsageError(f"--{name}={value}: a value cannot start with '--'")
        if is_path_flag(name) and not value.strip():
            # draccus reads "" as Path(".") and the verb would silently use the current folder.
            raise PathFieldError(name, value, "a path (an empty value would mean the current folder)")
        if name == CONFIG_FLAG:
            config_file(value)
        elif name.rsplit(".", 1)[-1] == "output_dir":
            output_dir(name, value)


def config_file(path: str | Path) -> dict:
    """The flags in a ``--config_path`` YAML file, or :class:`ConfigFileError` saying what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise ConfigFileError(path, "no such file" if not path.exists() else "not a file")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigFileError(path, f"unreadable ({err})") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or "malformed"
        raise ConfigFileError(path, f"not valid YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigFileError(path, f"expected a mapping of flags, got a YAML {type(data).__name__}")
    return data


def parse_config[T](config_class: type[T], args: Sequence[str] | None, prog: str) -> T:
    """``draccus.parse`` that raises instead of printing usage and exiting: an unknown flag is a
    :class:`UsageError`, a bad value draccus's ``DecodingError`` or the config's own error."""
    args = list(args or [])
    check_command_line(args)
    try:
        return draccus.parse(config_class, args=args, prog=prog, exit_on_error=False)
    except argparse.ArgumentError as err:  # e.g. a flag given without its value: ``--quick``
        raise UsageError(str(err)) from None
    except draccus.utils.DraccusException as err:
        if isinstance(err, draccus.utils.ParsingError):
            raise
        raise UsageError(str(err).strip().splitlines()[0]) from None
    except (AttributeError, TypeError, ValueError, yaml.YAMLError) as err:
        if is_project_error(err):
            raise  # a config's own validation: its message names the field
        # The parser itself failed on a value it did not expect: still the command line's fault.
        raise UsageError(f"cannot parse the flags {' '.join(args)!r} ({type(err).__name__}: {err})") from None


def _nearest_existing(path: Path) -> Path:
    path = path.absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _probe_writable(field: str, path: Path, folder: Path) -> None:
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".roboassist-probe-", dir=folder))
    except OSError as err:
        raise PathFieldError(field, str(path), f"a writable folder ({folder}: {err.strerror})") from None


def output_dir(field: str, path: str | Path) -> Path:
    """``path`` as a folder this process can create or write into, else :class:`PathFieldError`."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise PathFieldError(field, str(path), "a folder (it is a file)")
    ancestor = _nearest_existing(path)
    if not ancestor.is_dir():
        raise PathFieldError(field, str(path), f"a folder that can be created ({ancestor} is a file)")
    _probe_writable(field, path, ancestor)
    return path


def output_file(field: str, path: str | Path) -> Path:
    """``path`` as a file that can be written: not a folder, in a folder that can be created."""
    path = Path(path)
    if path.is_dir():
        raise PathFieldError(field, str(path), "a file path (it is a folder)")
    output_dir(field, path.parent)
    return path


def input_dir(field: str, path: str | Path) -> Path:
    path = Path(path)
    if not path.is_dir():
        raise PathFieldError(field, str(path), "an existing folder" if not path.exists() else "a folder")
    if not os.access(path, os.R_OK | os.X_OK):
        raise PathFieldError(field, str(path), "a readable folder")
    return path


def input_file(field: str, path: str | Path, text: bool = False) -> Path:
    """``path`` as an existing readable file (``text``: UTF-8 text, as YAML recipes are)."""
    path = Path(path)
    if not path.is_file():
        raise PathFieldError(field, str(path), "an existing file" if not path.exists() else "a file")
    try:
        with path.open("rb") as f:
            if text:
                f.read().decode("utf-8")
    except OSError as err:
        raise PathFieldError(field, str(path), f"a readable file ({err.strerror})") from None
    except UnicodeDecodeError as err:
        raise PathFieldError(field, str(path), f"UTF-8 text (byte {err.start} is not)") from None
    return path
