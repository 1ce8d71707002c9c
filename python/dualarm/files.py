"""Writing output files safely: whole or not at all, and never through what is already there.

Results, streamed log chunks, animations, recordings, exports and sweep tables go through
:func:`write_new` (the CLI's small summaries, metrics.json and the markdown tables, are written
directly into the output folder it checked before the run): an existing file is refused unless
the caller asks to replace it, and then the new content is written to a temporary file beside
it and renamed over it, so that a reader never sees half a file and a symlink at the target is
replaced, not followed.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from dualarm.errors import ResultFileError


def refuse_existing(*paths: Path) -> None:
    """Raises :class:`ResultFileError` naming the first of `paths` that exists (or is a link)."""
    for p in paths:
        if p.exists() or p.is_symlink():
            raise ResultFileError(f"{p}: exists; pass overwrite=True to replace it")


def write_new(out: Path, write: Callable[[Path], None], overwrite: bool = False) -> Path:
    """Has `write` fill a temporary file beside `out`, then renames it over `out`. The temporary
    name ends in `out`'s suffix, from which numpy, Pillow and ffmpeg pick their format. Refuses
    an existing `out` without `overwrite`; on failure the temporary file is removed."""
    if not overwrite:
        refuse_existing(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}.", suffix=f".part{out.suffix}")
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        # mkstemp creates the file for its owner only; an output file takes the usual permissions.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out


def write_csv(out: Path, rows: list[dict[str, object]]) -> Path:
    """Writes `rows` as CSV (the first row's keys as the header), replacing `out` atomically."""
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=list(rows[0]) if rows else [])
    writer.writeheader()
    writer.writerows(rows)
    return write_new(out, lambda p: p.write_text(text.getvalue(), newline=""), overwrite=True)
