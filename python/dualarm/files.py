"""Writing output files safely: whole or not at all, and never through what is already there.

Results, streamed log chunks, animations, recordings, exports, sweep tables and the CLI's
summaries go through :func:`write_new`: an existing file is refused unless the caller asks to
replace it, and then the new content is written to a temporary file beside it and renamed over
it, so that a reader never sees half a file and a symlink at the target is replaced, not
followed. A Ctrl-C while a file is written waits until it is (:func:`deferred_interrupt`); a
caller that writes several files as one (a result's pair, a command's output folder) holds it
over all of them.
"""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

from dualarm.errors import HeldInterrupt, ResultFileError

#: Whether the main thread is inside a :func:`deferred_interrupt` block.
_deferring = False


@contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Holds a Ctrl-C (SIGINT) until the block is done, then raises it as
    :class:`~dualarm.errors.HeldInterrupt` (a ``KeyboardInterrupt``): the results the block
    writes are whole, and the caller still sees the interrupt. A second Ctrl-C within the block
    raises ``KeyboardInterrupt`` at once; the write it cuts short leaves no file behind (see
    :func:`write_new`).

    Only in the main thread, where Python delivers signals (a write in a worker thread completes
    as it is), and only where SIGINT has Python's own handler: one ignored (a process started in
    the background) stays ignored, and a handler the application installed is left to it. A block
    within another is part of the outer one, which alone raises."""
    global _deferring
    if (
        _deferring
        or threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    held: list[int] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        if held:
            signal.default_int_handler(signum, frame)
        held.append(signum)

    signal.signal(signal.SIGINT, hold)
    _deferring = True
    try:
        yield
    finally:
        _deferring = False
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if held:
        raise HeldInterrupt("interrupted while writing results: held until they were written")


def refuse_existing(*paths: Path) -> None:
    """Raises :class:`ResultFileError` naming the first of `paths` that exists (or is a link)."""
    for p in paths:
        if p.exists() or p.is_symlink():
            raise ResultFileError(f"{p}: exists; pass overwrite=True to replace it")


def write_new(out: Path, write: Callable[[Path], None], overwrite: bool = False) -> Path:
    """Has `write` fill a temporary file beside `out`, then renames it over `out`. The temporary
    name ends in `out`'s suffix, from which numpy, Pillow and ffmpeg pick their format. Refuses
    an existing `out` without `overwrite`; on failure (a second Ctrl-C included) the temporary
    file is removed. A Ctrl-C while it writes is raised once `out` is in place."""
    if not overwrite:
        refuse_existing(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with deferred_interrupt():
        fd, name = tempfile.mkstemp(
            dir=out.parent, prefix=f".{out.stem}.", suffix=f".part{out.suffix}"
        )
        os.close(fd)
        tmp = Path(name)
        try:
            write(tmp)
            # mkstemp creates the file for its owner only; an output file takes the usual
            # permissions.
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, out)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    return out


def write_text(out: Path, text: str) -> Path:
    """Writes `text` to `out`, replacing it atomically (a summary in a command's output folder)."""
    return write_new(out, lambda p: p.write_text(text), overwrite=True)


def write_json(out: Path, value: object) -> Path:
    """Writes `value` as indented JSON to `out`, replacing it atomically."""
    return write_text(out, json.dumps(value, indent=2) + "\n")


def write_csv(out: Path, rows: list[dict[str, object]]) -> Path:
    """Writes `rows` as CSV (the first row's keys as the header), replacing `out` atomically."""
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=list(rows[0]) if rows else [])
    writer.writeheader()
    writer.writerows(rows)
    return write_new(out, lambda p: p.write_text(text.getvalue(), newline=""), overwrite=True)
