"""Sources of key press/release events for the keyboard teleoperator.

- :class:`QueueKeySource`: events put in by code (tests, a GUI, a remote client); always available.
- :class:`ScriptedKeySource`: a fixed key sequence, one segment per key held for some polls
  (``"w:20,c:10,_:5"``): headless runs of the stock CLIs and tests.
- :class:`PynputKeySource`: the physical keyboard through ``pynput`` (needs pynput and a display:
  X11, macOS or Windows; not Wayland or headless machines).

Keys are named as pynput names them: the character for printable keys (lower case), otherwise the
key's name (``up``, ``down``, ``space``, ...).
"""

from __future__ import annotations

import importlib.util
import logging
import queue
from typing import Any, Protocol

from roboassist_vla.teleoperators.display import has_display
from roboassist_vla.teleoperators.exceptions import TeleopConfigError, TeleopDeviceError

logger = logging.getLogger(__name__)
KeyEvent = tuple[str, bool]  # (key name, pressed)
SOURCES = ("auto", "pynput", "queue", "script")
NO_KEY = "_"


class KeyEventSource(Protocol):
    def start(self) -> None: ...

    def stop(self) -> None: ...

    def poll(self) -> list[KeyEvent]:
        """Events since the last poll, oldest first."""
        ...


class QueueKeySource:
    """Key events injected by code (thread-safe)."""

    def __init__(self) -> None:
        self._events: queue.Queue[KeyEvent] = queue.Queue()

    def press(self, key: str) -> None:
        self._events.put((key, True))

    def release(self, key: str) -> None:
        self._events.put((key, False))

    def start(self) -> None:
        """Nothing to start."""

    def stop(self) -> None:
        """Nothing to stop."""

    def poll(self) -> list[KeyEvent]:
        events: list[KeyEvent] = []
        while True:
            try:
                events.append(self._events.get_nowait())
            except queue.Empty:
                return events


class ScriptedKeySource:
    """Holds each key of ``script`` for its number of polls, in order, then no key.

    ``script``: comma-separated ``key:polls`` segments; ``_`` holds no key (a pause).
    """

    def __init__(self, script: str) -> None:
        self.segments: list[tuple[str, int]] = []
        for part in (p.strip() for p in script.split(",") if p.strip()):
            key, sep, count = part.rpartition(":")
            if not sep or not key or not count.isdigit():
                raise TeleopConfigError("teleop.key_script", part, "segments like 'w:20' (key:polls)")
            self.segments.append((key, int(count)))
        self._poll = 0
        self._held: str | None = None

    def start(self) -> None:
        self._poll = 0
        self._held = None

    def stop(self) -> None:
        """Nothing to stop."""

    @property
    def exhausted(self) -> bool:
        """The last poll came after the script's end (every segment had been played)."""
        return self._poll > sum(count for _, count in self.segments)

    def key_at(self, poll: int) -> str | None:
        """The key held at the ``poll``-th poll (0-based), or None."""
        for key, count in self.segments:
            if poll < count:
                return None if key == NO_KEY else key
            poll -= count
        return None

    def poll(self) -> list[KeyEvent]:
        key = self.key_at(self._poll)
        self._poll += 1
        events: list[KeyEvent] = []
        if key != self._held:
            if self._held is not None:
                events.append((self._held, False))
            if key is not None:
                events.append((key, True))
            self._held = key
        return events


class PynputKeySource(QueueKeySource):
    """The physical keyboard, through a pynput listener thread."""

    def __init__(self) -> None:
        super().__init__()
        self._listener: Any = None

    def start(self) -> None:
        from pynput import keyboard

        self._listener = keyboard.Listener(
            on_press=lambda key: self._events.put((key_name(key), True)),
            on_release=lambda key: self._events.put((key_name(key), False)),
        )
        self._listener.start()

    def stop(self) -> None:
        if self._listener is not None:
            self._listener.stop()
            self._listener = None


def key_name(key: Any) -> str:
    """pynput's key object as our key name."""
    char = getattr(key, "char", None)
    return char.lower() if char else str(getattr(key, "name", key))


def pynput_available() -> bool:
    return importlib.util.find_spec("pynput") is not None


def make_key_source(source: str, script: str = "") -> KeyEventSource:
    """The event source for ``--teleop.source`` (``auto``: pynput when it can capture, else a queue;
    ``script``: :class:`ScriptedKeySource` of ``script``)."""
    if source not in SOURCES:
        raise TeleopConfigError("teleop.source", source, f"one of {list(SOURCES)}")
    if source == "script":
        return ScriptedKeySource(script)
    can_capture = pynput_available() and has_display()
    if source == "pynput" and not can_capture:
        why = "pynput is not installed" if not pynput_available() else "no display (DISPLAY unset)"
        raise TeleopDeviceError(f"teleop.source=pynput: cannot read the keyboard: {why}")
    if source == "pynput" or (source == "auto" and can_capture):
        return PynputKeySource()
    if source == "auto":
        logger.warning(
            "keyboard teleop: %s; keys come only from injected events (teleop.events)",
            "pynput is not installed" if not pynput_available() else "no display",
        )
    return QueueKeySource()
