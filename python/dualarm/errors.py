"""The exceptions the package raises beside the scenario's ``ValueError`` (which names the key),
but for :class:`~dualarm.SimulationError`, which carries a result and is defined beside
:class:`~dualarm.Result` in :mod:`dualarm.simulation` (so that this module, below every other,
imports none of them)."""

from __future__ import annotations


class Error(Exception):
    """Base of the package's own exceptions."""


class ResultFileError(Error, ValueError):
    """A result file that cannot be written or read; the message names the file."""


class ScenarioError(Error, ValueError):
    """A scenario that does not load or build; the message starts with the dotted key at fault."""


class HeldInterrupt(KeyboardInterrupt):
    """A Ctrl-C that came while results were written, raised once they are written whole
    (:func:`dualarm.files.deferred_interrupt`). A ``KeyboardInterrupt``, so that it stops what
    called the write as any Ctrl-C would."""
