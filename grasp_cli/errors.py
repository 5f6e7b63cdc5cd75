"""One exception hierarchy for the whole tool; every message says what to change."""

from __future__ import annotations


class GraspError(Exception):
    """Base class of every error the tool raises on purpose."""

    exit_code = 3


class InputError(GraspError):
    """The user's input is wrong; the message says where and how to fix it."""

    exit_code = 2


class ExpressionError(InputError):
    """An expression does not follow the documented grammar.

    ``position`` is the 0-based character offset of the offending character in ``text``.
    """

    def __init__(self, message: str, text: str, position: int) -> None:
        self.text = text
        self.position = position
        self.reason = message
        super().__init__(f"{message} at character {position + 1} of {text!r}")


class FileError(InputError):
    """An input file could not be read or does not validate.

    ``problems`` holds one human-readable line per problem, already prefixed with its location
    (``file:line:col: field: what was expected``).
    """

    what = "file"

    def __init__(self, path: str, problems: list[str], what: str | None = None) -> None:
        self.path = path
        self.problems = problems
        lines = "\n".join(f"  • {p}" for p in problems)
        super().__init__(f"Invalid {what or self.what} {path}:\n{lines}")


class ScenarioError(FileError):
    """A scenario (or a batch's template scenario) is wrong."""

    what = "scenario"


class GraspsFileError(FileError):
    """A grasps file (or a plan.json read as one) is wrong."""

    what = "grasps file"


class BatchFileError(FileError):
    """A batch file is wrong."""

    what = "batch file"


class SolverError(GraspError):
    """The LP solver ended neither optimal nor infeasible, even after a retry."""
