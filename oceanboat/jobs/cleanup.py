"""Leaving nothing behind on Ctrl-C and SIGTERM: temporary outputs, lock files, child processes.

Outputs are written to temporary names and renamed (:mod:`oceanboat.rendering.outputs`);
while one is being written its temporary path is *tracked* here, and so are
an export's staging folder and an output folder's lock file. The command
line (:func:`exit_cleanly_on_signals`) watches for SIGINT and SIGTERM from a
thread woken by the signal itself (``signal.set_wakeup_fd``), so it answers
even while the main thread is inside a long Mitsuba kernel: it removes what
is tracked, ends the child processes (ffmpeg, Dask's workers), prints one
line and exits with 128 + the signal's number (130, 143).

The tracked set is process state by nature (a signal has no other way to
find it); nothing else is kept here, and library callers that never enter
:func:`exit_cleanly_on_signals` see only ``KeyboardInterrupt`` as usual.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import threading
from pathlib import Path

_TRACKED: dict[str, str] = {}  # path → "file" or "tree"
_GUARD = threading.Lock()


def track(path, kind: str = "file") -> None:
    """Remove ``path`` (a file, or with ``kind="tree"`` a folder) if the process is stopped."""
    with _GUARD:
        _TRACKED[str(path)] = kind


def untrack(path) -> None:
    """``path`` is finished (renamed into place, or removed): stop tracking it."""
    with _GUARD:
        _TRACKED.pop(str(path), None)


def remove_tracked() -> None:
    """Remove every tracked temporary file and folder (errors are ignored: we are leaving)."""
    with _GUARD:
        items = list(_TRACKED.items())
        _TRACKED.clear()
    for path, kind in items:
        with contextlib.suppress(OSError):
            if kind == "tree":
                shutil.rmtree(path)
            else:
                os.unlink(path)


def child_processes() -> list[int]:
    """Process ids whose parent is this process (Linux ``/proc``; empty elsewhere)."""
    me, children = os.getpid(), []
    proc = Path("/proc")
    if not proc.is_dir():
        return children
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[-1].split()
        if len(fields) > 1 and fields[1] == str(me):
            children.append(int(entry.name))
    return children


def end_children() -> None:
    """SIGTERM to every child process (ffmpeg, Dask's nannies end their workers)."""
    for pid in child_processes():
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGTERM)


@contextlib.contextmanager
def exit_cleanly_on_signals(messages: dict[int, str]):
    """Within the block, SIGINT/SIGTERM remove what is tracked, end children and exit.

    Parameters
    ----------
    messages
        The line printed (to stderr) for each signal handled, by signal number.

    Only in the main thread (signals are delivered there); elsewhere a no-op.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    read_end, write_end = os.pipe()
    os.set_blocking(write_end, False)
    previous_fd = signal.set_wakeup_fd(write_end, warn_on_full_buffer=False)
    # A Python-level handler makes the C handler write the signal to the wakeup fd;
    # the no-op keeps KeyboardInterrupt from unwinding the main thread halfway.
    previous = {number: signal.signal(number, lambda *_: None) for number in messages}

    def watch() -> None:
        while True:
            try:
                data = os.read(read_end, 1)
            except OSError:
                return
            if not data:
                return
            number = data[0]
            if number in messages:
                remove_tracked()
                end_children()
                with contextlib.suppress(OSError):
                    os.write(2, (messages[number] + "\n").encode("utf-8"))
                os._exit(128 + number)

    watcher = threading.Thread(target=watch, name="oceanboat-signals", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        signal.set_wakeup_fd(previous_fd)
        for number, handler in previous.items():
            signal.signal(number, handler)
        os.close(write_end)
        watcher.join(timeout=1.0)
        os.close(read_end)
