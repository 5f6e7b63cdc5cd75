"""What every command shares: logging, the output folder, the inputs of the commands that read
saved grasps, failures turned into messages and exit codes, interruptions (Ctrl-C, SIGTERM)
that leave nothing half-written, and the garbage collector's start-up and exit."""

from __future__ import annotations

import functools
import gc
import logging
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import typer

from grasp_cli.errors import GraspError, InputError
from grasp_cli.progress import Silent

if TYPE_CHECKING:
    from rich.console import Console

    from grasp_cli.model.grasps_file import GraspsDocument
    from grasp_cli.model.scenario import Scenario


@functools.cache
def err_console() -> Console:
    """Where messages go: rich on stderr, never wrapped (messages name paths). Made at its first
    use, so a quiet command that has nothing to say does not import rich."""
    from rich.console import Console

    return Console(stderr=True, soft_wrap=True)


@contextmanager
def progress_view(quiet: bool) -> Iterator[Any]:
    """The planner's progress bars on a terminal (terminal.ProgressView); none when quiet or
    written to a file, and when quiet rich is not imported."""
    if quiet:
        yield Silent()
        return
    from rich.console import Console

    from grasp_cli.terminal import ProgressView

    console = Console()
    with ProgressView(console, enabled=console.is_terminal) as view:
        yield view


#: where a command writes when no -o is given: grasp-out/NAME
OUTPUT_ROOT = Path("grasp-out")


def output_folder(output: str | Path | None, name: str) -> Path:
    """``output``, else ``grasp-out/NAME``.

    Raises:
        InputError: if that is a file (before any work is done for it).
    """
    folder = Path(output) if output else OUTPUT_ROOT / name
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder} is a file, not a folder: give the reports' folder (-o) "
                         "a new name or an existing folder's")  # fmt: skip
    return folder


@dataclass(frozen=True)
class SavedGrasps:
    """A scenario and the saved grasps to use with it (``grasp score``, ``verify``, ``show``)."""

    scenario: Scenario
    document: GraspsDocument
    source: str  # the grasps file's path, for messages
    warnings: list[str]  # the grasps came from another scenario (used with --force)


def load_saved(grasps_path: str, scenario_path: str, force: bool) -> SavedGrasps:
    """Read the scenario and the grasps file, and check that one was made for the other.

    Raises:
        InputError: if either file is wrong, or the grasps came from another scenario and
            ``force`` is not given.
    """
    from grasp_cli.model.grasps_file import check_origin, load_grasps
    from grasp_cli.model.scenario import load_scenario

    scn = load_scenario(scenario_path)
    doc = load_grasps(grasps_path)
    warnings = check_origin(doc, scn, grasps_path, scenario_path, force)
    inputs_loaded()
    return SavedGrasps(scn, doc, grasps_path, warnings)


@dataclass
class ReportRun:
    """What ``grasp score`` or ``grasp verify`` did: the document written and where, and any
    warning."""

    document: dict[str, Any]
    paths: dict[str, str]
    warnings: list[str]


def shown(paths: dict[str, Path]) -> dict[str, str]:
    """Written files by what they are, as the summaries print them."""
    return {k: str(v) for k, v in paths.items()}


def warn(warnings: list[str]) -> None:
    for warning in warnings:
        err_console().print(f"warning: {warning}", style="yellow", highlight=False, markup=False)


def configure_logging(debug: bool, quiet: bool = False) -> None:
    """Warnings (or everything, with --debug) to stderr; and, unless quiet, the progress lines
    of long steps that have no bar (a mesh decomposition), terminal or log file alike."""
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.WARNING, format="%(name)s: %(message)s"
    )
    progress = logging.getLogger("grasp.progress")
    progress.propagate = False
    progress.handlers.clear()
    progress.setLevel(logging.WARNING if quiet else logging.INFO)
    if not quiet:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        progress.addHandler(handler)


@contextmanager
def caught_warnings(quiet: bool) -> Iterator[list[str]]:
    """Every warning the package logs while the block runs, once each and in order, for the
    report (plan.json); ``quiet`` keeps them off stderr, where -q promises nothing."""
    caught: list[str] = []

    class _Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            message = record.getMessage()
            if message not in caught:
                caught.append(message)

    logger = logging.getLogger("grasp_cli")
    handler = _Keep(logging.WARNING)
    logger.addHandler(handler)
    propagate = logger.propagate
    logger.propagate = not quiet
    try:
        yield caught
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


INTERRUPTED = "interrupted: reports already in place were left as they were"


@contextmanager
def guard(debug: bool) -> Iterator[None]:
    """Turn every failure inside a command into a message and an exit code."""
    try:
        yield
    except KeyboardInterrupt:
        err_console().print(INTERRUPTED, style="yellow")
        raise typer.Exit(130) from None
    except (typer.Exit, typer.Abort):
        raise
    except Exception as exc:
        fail(exc, debug)


def fail(exc: Exception, debug: bool) -> NoReturn:
    """Report a failure without a traceback (unless --debug) and exit with its code:
    2 for bad input (or a file that cannot be read or written), 3 for an internal failure."""
    if debug:
        raise exc
    if isinstance(exc, GraspError):
        message, code = str(exc), exc.exit_code
    elif isinstance(exc, OSError):
        where = f" {exc.filename}" if exc.filename else ""
        message, code = f"cannot access{where}: {exc.strerror or exc}", 2
    else:
        message = (
            f"internal error ({type(exc).__name__}: {exc}); this is a bug in grasp: rerun with "
            "--debug for the traceback and report it"
        )
        code = 3
    err_console().print(f"error: {message}", highlight=False, markup=False, style="red")
    raise typer.Exit(code)


_interrupted = False


def terminate(signum: int, frame: object) -> None:
    """Ctrl-C and SIGTERM: unwind (so temporary files are removed), and remember it, since a
    KeyboardInterrupt raised while a finaliser runs is printed and dropped by Python; the
    command checks again before it writes anything."""
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def check_interrupt() -> None:
    """Raise the interruption a finaliser swallowed, if any (before reports are written)."""
    if _interrupted:
        raise KeyboardInterrupt


def unraisable(info: Any) -> None:
    """An interruption that landed in a finaliser is kept for :func:`check_interrupt` (not
    printed as an ignored exception); anything else goes to Python's own hook."""
    if isinstance(info.exc_value, KeyboardInterrupt):
        return
    sys.__unraisablehook__(info)


@contextmanager
def collection_after_start() -> Iterator[None]:
    """The whole command, the collector off until its inputs are loaded (:func:`inputs_loaded`)
    and its heap frozen at the end.

    A command's imports and its scenario's models make some 40,000 objects that live to the
    end. Collecting while they are made finds nothing to free, and Python's collections at
    exit scanned them all again: about a tenth of the bulb's whole ``grasp plan`` and of
    ``grasp --help`` (docs/performance.md, "Start-up").
    """
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()


def inputs_loaded() -> None:
    """The command's modules and inputs are in place: they are left out of every collection
    from here on, and collection resumes for what the work makes. Only under
    :func:`collection_after_start` (a library caller's collector is not touched)."""
    if not gc.isenabled():
        gc.freeze()
        gc.enable()


def install_handlers() -> None:
    """Ctrl-C and SIGTERM go through :func:`terminate` (unless SIGINT is someone else's)."""
    sys.unraisablehook = unraisable
    signal.signal(signal.SIGTERM, terminate)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, terminate)


class Checked:
    """Progress that also raises an interruption a finaliser swallowed."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    def start(self, phase: str, total: int) -> None:
        check_interrupt()
        self._inner.start(phase, total)

    def advance(self, amount: int = 1) -> None:
        check_interrupt()
        self._inner.advance(amount)
