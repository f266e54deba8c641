"""Child processes that die with the process that forked them (Linux ``PR_SET_PDEATHSIG``).

LeRobot encodes each camera's video in a ``ProcessPoolExecutor`` worker (forked). A recording killed
with ``kill -9`` cannot shut its pool down, and the workers then wait forever on the pool's pipe and
futex. A fork hook asks the kernel to send every child SIGKILL when its parent dies, and the child
exits at once if the parent died before the hook ran, so a killed recording leaves nothing running.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys

_PR_SET_PDEATHSIG = 1
_state = {"installed": False, "forking_pid": 0}


def _before_fork() -> None:
    _state["forking_pid"] = os.getpid()


def _after_fork_in_child() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
        return  # not allowed here (e.g. a seccomp profile): the child lives as before
    if os.getppid() != _state["forking_pid"]:
        os._exit(1)  # the parent is already gone: the kernel will not signal for it


def children_die_with_parent() -> None:
    """From now on, every child this process forks (and theirs) gets SIGKILL when its parent dies.

    Idempotent; a no-op outside Linux. Applies to ``fork``-started children (multiprocessing's and
    concurrent.futures' default on Linux), and is inherited through ``exec``. The kernel ties the
    signal to the forking *thread*, so this suits processes that fork from their main thread, as the
    recorder's LeRobot writer does; it is installed by the recorder, not for every verb.
    """
    if _state["installed"] or not sys.platform.startswith("linux"):
        return
    os.register_at_fork(before=_before_fork, after_in_child=_after_fork_in_child)
    _state["installed"] = True
