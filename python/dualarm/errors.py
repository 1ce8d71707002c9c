"""The exceptions the package raises beside the scenario's ``ValueError`` (which names the key)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from dualarm.simulation import Result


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


class SimulationError(Error, RuntimeError):
    """A run that stopped early: the plant failed, or the loop's watch found what makes the rest
    of the run meaningless (a non-finite valve command, a rigid grasp whose closure drifted).

    Says when and where: ``time`` (s), ``arm`` and ``joint`` (0-based, or None), ``quantity``
    and its ``value``; ``result`` is the partial :class:`~dualarm.Result`, its log kept up to
    the tick that failed."""

    def __init__(self, stop: dict, result: Result) -> None:
        self.stop = stop
        self.time: float = stop["time"]
        self.arm: int | None = stop["arm"]
        self.joint: int | None = stop["joint"]
        self.quantity: str = stop["quantity"]
        self.value: float = stop["value"]
        self.reason: str = stop["reason"]
        self.result = result
        where = "".join(
            f", {label} {index + 1}"
            for label, index in (("arm", self.arm), ("joint", self.joint))
            if index is not None
        )
        super().__init__(f"the run stopped at t = {self.time:.3f} s{where}: {self.reason}")

    def __reduce__(self) -> tuple:
        # Through its arguments, so that it crosses to and from a process pool or a cluster.
        return (SimulationError, (self.stop, self.result))
