"""Progress bars and the package's logger.

Every long operation (a run, ``run_many``, ``reproduce``, ``compare``, ``faults``) shows a tqdm bar
on stderr: by default only when stderr is a terminal, so that logs and pipes stay clean;
``progress=True`` or ``False`` forces it either way. The library reports through the ``dualarm``
logger and prints nothing itself; it carries a ``NullHandler``, so nothing appears unless the
application (the CLI with ``-v``, or a user's ``logging.basicConfig``) configures logging.
"""

from __future__ import annotations

import logging

from tqdm import tqdm

logger = logging.getLogger("dualarm")
logger.addHandler(logging.NullHandler())


def bar(total: float, desc: str, unit: str, show: bool | None = None) -> tqdm:
    """A tqdm bar on stderr; `show` None shows it only on a terminal (tqdm's own test)."""
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        dynamic_ncols=True,
        disable=None if show is None else not show,
    )
