"""The exceptions the package raises beside the scenario's ``ValueError`` (which names the key)."""

from __future__ import annotations


class Error(Exception):
    """Base of the package's own exceptions."""


class ResultFileError(Error, ValueError):
    """A result file that cannot be written or read; the message names the file."""


class ScenarioError(Error, ValueError):
    """A scenario that does not load or build; the message starts with the dotted key at fault."""
