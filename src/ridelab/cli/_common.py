"""Helpers shared by the command modules: one error policy (:func:`guarded`), ``--set``
parsing, progress reporting and the help layout (:class:`RidelabGroup`)."""

from __future__ import annotations

import functools
import logging
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import BrokenExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

import click
import typer
from typer.core import TyperCommand, TyperGroup

from ridelab.errors import (
    ParameterError,
    ParameterTypeError,
    RidelabError,
    ScenarioError,
    WorkerDiedError,
    excerpt,
)

#: help format of every command: click's plain text (Typer's rich/markdown help imports rich,
#: which triples the start-up of ``ridelab --help``)
HELP_MARKUP = None

__all__ = [
    "DEPRECATED_OPTIONS",
    "RidelabCommand",
    "RidelabGroup",
    "StageProgress",
    "USER_ERRORS",
    "configure_logging",
    "describe_error",
    "fail",
    "guarded",
    "hint_tangent",
    "info",
    "is_quiet",
    "model_from_cli",
    "output_folder",
    "parameter_table",
    "parse_overrides",
    "progress_reporter",
    "set_quiet",
    "tangent_ignored",
]

#: what bad input, a bad path, a full disk or a problem too large for the machine raises;
#: shown as one line, exit code 2 (UnicodeDecodeError is a ValueError; ridelab's own errors
#: may also be KeyError/RuntimeError; ArithmeticError: OverflowError, ZeroDivisionError,
#: FloatingPointError; a dead pool worker: BrokenExecutor, a RuntimeError)
USER_ERRORS = (
    RidelabError,
    OSError,
    TypeError,
    ValueError,
    ArithmeticError,
    MemoryError,
    RecursionError,
    BrokenExecutor,
)
#: exit code of an error that is a bug in ridelab (not in the input): one line too
EXIT_INTERNAL = 1
#: exit code of an interrupted command (128 + SIGINT)
EXIT_INTERRUPTED = 130
#: exit code when the reader of stdout went away (``ridelab ... | head``): 128 + SIGPIPE
EXIT_BROKEN_PIPE = 141
#: the most characters of one error line, and the most lines of one error
MAX_LINE = 400
MAX_LINES = 40

_TRUE = ("true", "1", "yes", "on")
_FALSE = ("false", "0", "no", "off")


def fail(message: Exception | str) -> NoReturn:
    """Print an error (its message names the parameter, value and rule) and exit with code 2."""
    text = message if isinstance(message, str) else describe_error(message)
    typer.secho(f"error: {_bounded(text)}", fg=typer.colors.RED, err=True)
    raise typer.Exit(code=2)


def _path_arguments(kwargs: dict) -> list[Path]:
    paths: list[Path] = []
    for value in kwargs.values():
        items = value if isinstance(value, list | tuple) else [value]
        paths.extend(p for p in items if isinstance(p, Path))
    return paths


def describe_error(exc: BaseException, paths: Sequence[Path] = ()) -> str:
    """One line for an error: ridelab's message, or for I/O and decoding errors the file;
    for memory, recursion and arithmetic errors and a dead worker what happened and what to
    change. At most :data:`MAX_LINES` lines of :data:`MAX_LINE` characters.

    Parameters
    ----------
    exc : Exception
        The error.
    paths : sequence of Path
        The command's path arguments: they name the file of a ``UnicodeDecodeError`` (which
        knows no file) or of an ``OSError`` without a file name (a full disk).
    """
    return _bounded(_describe(exc, paths))


def _resource_message(exc: BaseException) -> str | None:
    """The one line of the errors that are not about one value: memory, recursion, overflow,
    division by zero, a dead worker; None for the others."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, MemoryError):
        return (
            f"out of memory ({text}): the problem is too large for this machine; use fewer "
            "points, records, frequencies or runs"
        )
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply (more levels than Python can follow)"
    if isinstance(exc, OverflowError):
        return (
            f"numeric overflow ({text}): a value is too large to compute with; check the "
            "magnitudes of the parameters and settings (e.g. 1e300)"
        )
    if isinstance(exc, ZeroDivisionError):
        return (
            f"division by zero ({text}): a parameter or setting makes a quantity zero or "
            "infinite; check the magnitudes of the parameters and settings"
        )
    if isinstance(exc, ArithmeticError):
        return f"arithmetic error ({text}): check the magnitudes of the parameters and settings"
    if isinstance(exc, BrokenExecutor) and not isinstance(exc, WorkerDiedError):
        return (
            "a worker process died abruptly (killed by a signal such as SIGKILL, or by the "
            "out-of-memory killer); finished results are kept, rerun to resume"
        )
    return None


def _bounded(text: str) -> str:
    """At most :data:`MAX_LINES` lines of at most :data:`MAX_LINE` characters: an error never
    echoes a whole 50 MB value nor a million problems."""
    lines = text.split("\n")
    if len(lines) <= MAX_LINES + 1:  # bounded already, or short
        return "\n".join(line if len(line) <= MAX_LINE else line[: MAX_LINE - 1] + "…"
                         for line in lines)  # fmt: skip
    kept = [line if len(line) <= MAX_LINE else line[: MAX_LINE - 1] + "…"
            for line in lines[:MAX_LINES]]  # fmt: skip
    if len(lines) > MAX_LINES:
        kept.append(f"  … and {len(lines) - MAX_LINES:,} more")
    return "\n".join(kept)


def _describe(exc: BaseException, paths: Sequence[Path]) -> str:
    resource = _resource_message(exc)
    if resource is not None:
        return resource
    if isinstance(exc, UnicodeDecodeError):
        files = [str(p) for p in paths if p.is_file()] or [str(p) for p in paths]
        where = " or ".join(repr(f) for f in files) or "an input file"
        return f"{where} is not UTF-8 text ({exc.reason} at byte {exc.start})"
    if isinstance(exc, OSError):
        reason = exc.strerror or str(exc) or type(exc).__name__
        if exc.filename is not None:
            return f"{str(exc.filename)!r}: {reason}"
        where = ", ".join(repr(str(p)) for p in paths)
        return f"{reason} (while reading or writing {where or 'a file'})"
    text = str(exc) or type(exc).__name__
    if isinstance(exc, ScenarioError):  # one problem per line, by design
        return text
    return " ".join(line.strip() for line in text.splitlines())


def guarded(command: Callable) -> Callable:
    """Decorator for every command: bad input, I/O and decoding errors, memory exhaustion,
    recursion, overflow, division by zero and a dead worker become one ``error: ...`` line
    with exit code 2 (never a traceback); an interrupt prints its message (e.g. how many tasks
    are done) and exits with code 130; a closed stdout (``| head``) ends quietly with 141;
    any other exception is a bug: one ``internal error: ...`` line, exit code 1 (the
    traceback with ``RIDELAB_DEBUG=1``)."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except (typer.Exit, typer.Abort):
            raise
        except (click.UsageError, typer.BadParameter):  # raised in a command: the usage line
            raise
        except KeyboardInterrupt as exc:
            typer.secho(str(exc) or "interrupted", fg=typer.colors.YELLOW, err=True)
            raise typer.Exit(code=EXIT_INTERRUPTED) from None
        except BrokenPipeError:
            quiet_broken_pipe()
        except USER_ERRORS as exc:
            fail(describe_error(exc, _path_arguments(kwargs)))
        except Exception as exc:  # noqa: BLE001 - a bug: still one line, unless debugging
            if os.environ.get("RIDELAB_DEBUG"):
                raise
            text = _bounded(" ".join(str(exc).split()) or "no message")
            typer.secho(
                f"internal error: {type(exc).__name__}: {text} (a bug in ridelab: please "
                "report it; RIDELAB_DEBUG=1 shows the traceback)",
                fg=typer.colors.RED,
                err=True,
            )
            raise typer.Exit(code=EXIT_INTERNAL) from None

    return wrapper


def quiet_broken_pipe() -> NoReturn:
    """The reader of stdout went away (``ridelab ... | head``): stop quietly, as ``cat``
    does, with exit code 141 (128 + SIGPIPE) and no "Broken pipe" message; stdout is pointed
    at ``/dev/null`` so that the interpreter's final flush does not complain either."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # pragma: no cover - no real stdout
        pass
    raise typer.Exit(code=EXIT_BROKEN_PIPE)


def output_folder(path: Path) -> Path:
    """Create the ``-o/--out`` folder now, so that an unwritable path fails before the work
    (the OSError names the path) rather than after it."""
    path.mkdir(parents=True, exist_ok=True)
    return path


# --- parameters and --set ------------------------------------------------------------------
def parameter_table(model) -> list[dict]:
    """Every parameter of a model: ``path``, ``value``, ``unit`` and ``doc`` (switches have
    unit ``"true/false"``), from :meth:`VehicleModel.parameters` and the field metadata."""
    from ridelab.model.params import parameter_fields

    parts = {p.name: p for p in (*model.bodies, *model.elements)}
    rows = []
    for path, value in model.parameters().items():
        owner, name = path.split(".", 1)
        field = parameter_fields(parts[owner]).get(name)
        meta = field.metadata if field is not None else {"unit": "true/false", "doc": "switch"}
        rows.append({"path": path, "value": value, "unit": meta["unit"], "doc": meta["doc"]})
    return rows


def _convert(path: str, text: str, current: Any, unit: str) -> float | bool:
    if isinstance(current, bool):
        word = text.lower()
        if word in _TRUE + _FALSE:
            return word in _TRUE
        raise ParameterTypeError(
            f"--set {path}={excerpt(text)}: {path} is a switch: expected true/false (or 1/0)"
        )
    try:
        value = float(text)
    except ValueError:
        raise ParameterTypeError(
            f"--set {path}={excerpt(text)}: expected a number in {unit} (now {current!r})"
        ) from None
    if not math.isfinite(value):
        raise ParameterError(f"--set {path}={excerpt(text)}: expected a finite number in {unit}")
    return value


def parse_overrides(model, items: list[str]) -> dict[str, float | bool]:
    """``--set PATH=VALUE`` strings to parameter changes, converted by the parameter's kind.

    Numbers are in the parameter's SI unit; switches take ``true/false/1/0/yes/no/on/off``.

    Raises
    ------
    ParameterError, ParameterTypeError, UnknownParameterError
        Naming the ``--set`` item, the parameter path and what was expected.
    """
    units = {row["path"]: row["unit"] for row in parameter_table(model)}
    changes: dict[str, float | bool] = {}
    for item in items:
        path, sep, text = item.partition("=")
        path, text = path.strip(), text.strip()
        if not sep or not path or not text:
            raise ParameterError(
                f"--set {excerpt(item)}: expected PATH=VALUE, e.g. body.mass=700"
            )
        if path in changes:
            raise ParameterError(
                f"--set {excerpt(path)}: given twice ({excerpt(item)}); give each path once"
            )
        try:
            current = model.get(path)  # UnknownParameterError listing the known names
        except (RidelabError, KeyError, ValueError, TypeError) as exc:
            raise _naming(exc, path, item) from None
        changes[path] = _convert(path, text, current, units.get(path, "SI units"))
    return changes


def _naming(exc: BaseException, path: str, item: str) -> BaseException:
    """``exc`` with ``--set ITEM:`` in front where its message does not name ``path``."""
    text = str(exc)
    if text.startswith("--set") or (path in text and len(path) > 0):
        return exc
    kind = type(exc) if isinstance(exc, RidelabError) else ParameterError
    return kind(f"--set {excerpt(item)}: {text}")


def _replace(model, changes: dict[str, float | bool]):
    """``model.replace(changes)``; an error names the ``--set`` item that caused it."""
    try:
        return model.replace(changes)
    except (RidelabError, ValueError, TypeError, ArithmeticError) as exc:
        culprit = _first_failing(model, changes)
        if culprit is None:
            raise
        raise _naming(exc, culprit, f"{culprit}={changes[culprit]!r}") from None


def _first_failing(model, changes: dict[str, float | bool]) -> str | None:
    for path, value in changes.items():
        try:
            model.replace({path: value})
        except (RidelabError, ValueError, TypeError, ArithmeticError):
            return path
    return None


def model_from_cli(preset: str, overrides: list[str] | None = None):
    """A preset with ``--set PATH=VALUE`` overrides (:func:`parse_overrides`)."""
    import ridelab as rl

    model = rl.preset(preset)
    changes = parse_overrides(model, list(overrides or []))
    return _replace(model, changes) if changes else model


def _tangent_arrays(model, speed: float) -> dict:
    """Every matrix of the linear tangent of ``model`` (M, C, K, input and output maps)."""
    import numpy as np

    from ridelab.model.system import linearize

    lin = linearize(model, speed=speed)
    arrays = {}
    for name in dir(lin):
        if name.startswith("_"):
            continue
        try:
            value = getattr(lin, name)
        except (AttributeError, RidelabError, ValueError, TypeError):
            continue
        if isinstance(value, np.ndarray):
            arrays[name] = value
    return arrays


def tangent_ignored(preset: str, overrides: list[str] | None, *, speed: float) -> list[str]:
    """The ``--set`` paths that change no matrix of the linear tangent about equilibrium
    (a Bouc–Wen spring's ``alpha``: its tangent is the same at every ``alpha``), each found
    by linearizing the preset with and without that one change.

    Parameters
    ----------
    preset : str
        The preset name.
    overrides : list of str
        The ``--set PATH=VALUE`` items.
    speed : float
        Vehicle speed, m/s.

    Returns
    -------
    list of str
        The paths whose change the linearized system does not see.
    """
    import numpy as np

    import ridelab as rl

    if not overrides:
        return []
    base_model = rl.preset(preset)
    changes = parse_overrides(base_model, list(overrides))
    base = _tangent_arrays(base_model, speed)
    ignored = []
    for path, value in changes.items():
        if base_model.get(path) == value:
            continue  # not a change
        other = _tangent_arrays(_replace(base_model, {path: value}), speed)
        if other.keys() == base.keys() and all(
            other[k].shape == base[k].shape and np.array_equal(other[k], base[k]) for k in base
        ):
            ignored.append(path)
    return ignored


def hint_tangent(preset: str, overrides: list[str] | None, *, speed: float,
                 remedy: str) -> None:
    """One ``hint:`` line on stderr when ``--set`` changes a parameter that the linear
    tangent ignores (:func:`tangent_ignored`), naming the paths and ``remedy``."""
    ignored = tangent_ignored(preset, overrides, speed=speed)
    if ignored and not is_quiet():
        typer.secho(
            f"hint: --set {', '.join(ignored)} changes nothing in the linear tangent about "
            f"equilibrium (the numbers are those without it); {remedy}",
            fg=typer.colors.YELLOW, err=True,
        )


# --- progress ------------------------------------------------------------------------------
class PlainProgress:
    """Progress as plain lines on stderr (logs, CI, pipes): one line each time another
    ``step`` of the work is done or ``interval_s`` has passed, and at the end."""

    def __init__(self, what: str, *, interval_s: float = 5.0, step: float = 0.1, echo=None):
        self.what = what
        self.interval_s = interval_s
        self.step = step
        self.echo = echo or (lambda line: typer.echo(line, err=True))
        self.start = self.last = time.monotonic()
        self.next_fraction = step

    def __call__(self, label: str, done: int, total: int) -> None:
        now = time.monotonic()
        fraction = done / total if total else 1.0
        if fraction < self.next_fraction and now - self.last < self.interval_s and done < total:
            return
        while self.next_fraction <= fraction:
            self.next_fraction += self.step
        self.last = now
        self.echo(
            f"progress: {done}/{total} {self.what} ({100 * fraction:.0f} %), "
            f"{now - self.start:.0f} s elapsed; {label}"
        )


class StageProgress:
    """Counted stage lines on stderr for work told in stages (``reproduce``):
    ``progress: stage k of n (12 s elapsed): <message>``; ``n`` may be unknown (None).
    Silent with ``--quiet``."""

    def __init__(self, total: int | None = None, *, prefix: str = "", echo=None):
        self.total = total
        self.prefix = prefix
        self.done = 0
        self.start = time.monotonic()
        self.echo = echo or (lambda line: typer.echo(line, err=True))

    def __call__(self, message: str) -> None:
        self.done += 1
        if is_quiet():
            return
        of = f" of {self.total}" if self.total else ""
        elapsed = time.monotonic() - self.start
        self.echo(f"progress: {self.prefix}stage {self.done}{of} ({elapsed:.0f} s elapsed): "
                  f"{message}")  # fmt: skip


@contextmanager
def progress_reporter(what: str, *, enabled: bool = True) -> Iterator[Callable | None]:
    """``progress(label, done, total)`` for long work: a rich bar on a terminal, plain lines
    (:class:`PlainProgress`) otherwise, None when ``enabled`` is false (``--json``) or the
    command runs with ``--quiet``."""
    if not enabled or is_quiet():
        yield None
        return
    if not sys.stderr.isatty():
        yield PlainProgress(what)
        return
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task(what, total=None)

        def progress(label: str, done: int, total: int) -> None:
            bar.update(task, completed=done, total=total, description=label)

        yield progress


# --- --quiet -------------------------------------------------------------------------------
_STATE = {"quiet": False}


def set_quiet(quiet: bool) -> None:
    """Switch ``--quiet`` on or off for this process (progress and info lines)."""
    _STATE["quiet"] = bool(quiet)


def is_quiet() -> bool:
    """Whether ``--quiet`` was given (``ridelab --quiet CMD`` or ``ridelab CMD --quiet``)."""
    return _STATE["quiet"]


def info(message: str) -> None:
    """An information line on stdout (``wrote ...``), left out with ``--quiet``."""
    if not is_quiet():
        typer.echo(message)


def _quiet_callback(value: bool) -> None:
    if value:
        set_quiet(True)


def _quiet_option():
    """The ``--quiet/-q`` parameter as Typer builds it (Typer carries its own click)."""

    def carrier(
        quiet: bool = typer.Option(
            False, "--quiet", "-q", is_eager=True, callback=_quiet_callback,
            help="Print no progress and no information lines (errors still).",
        ),
    ) -> None:  # pragma: no cover - only its parameter is used
        """The carrier of ``--quiet``."""

    holder = typer.Typer()
    holder.command()(carrier)
    param = typer.main.get_command(holder).params[0]
    param.expose_value = False
    return param


class _CliLogHandler(logging.Handler):
    """The ``ridelab`` logger's records on the current stderr, one ``info: ...`` line each,
    none with ``--quiet``."""

    def emit(self, record: logging.LogRecord) -> None:
        if is_quiet() and record.levelno < logging.WARNING:
            return
        try:
            typer.echo(f"{record.levelname.lower()}: {record.getMessage()}", err=True)
        except Exception:  # noqa: BLE001 - logging must never break a command
            self.handleError(record)


def configure_logging() -> None:
    """Show the ``ridelab`` logger's notices (INFO and up, e.g. "compiling the kernels, about
    5 s") on stderr, as every command does; ``--quiet`` leaves out all but warnings. Added
    once per process."""
    logger = logging.getLogger("ridelab")
    if not any(isinstance(h, _CliLogHandler) for h in logger.handlers):
        logger.addHandler(_CliLogHandler())
    logger.setLevel(logging.INFO)


# --- deprecated option spellings -----------------------------------------------------------
#: the old spellings of options, per command (``"road generate"`` for a subcommand): each is
#: still accepted, hidden from the help, and prints one deprecation line on stderr
DEPRECATED_OPTIONS: dict[str, dict[str, str]] = {
    "frf": {"--n": "--n-f", "--fmax": "--f-max", "--fmin": "--f-min"},
    "simulate": {"--n": "--n-runs", "--method": "--integrator"},
    "sweep": {"--n": "--n-values"},
    "control": {"--n": "--n-runs", "--fmax": "--f-max"},
    "hbm": {"--method": "--solver"},
    "road generate": {"--method": "--synthesis"},
}


def _rewrite(args: list[str], mapping: dict[str, str], command: str) -> list[str]:
    out: list[str] = []
    head = args[: args.index("--")] if "--" in args else args
    quiet = is_quiet() or "--quiet" in head or "-q" in head
    for k, arg in enumerate(args):
        if arg == "--":
            out.extend(args[k:])
            break
        name, eq, value = arg.partition("=")
        if name in mapping:
            new = mapping[name]
            if not quiet:
                typer.secho(f"warning: `ridelab {command} {name}` is deprecated: use {new}",
                            fg=typer.colors.YELLOW, err=True)
            arg = new + eq + value
        out.append(arg)
    return out


def _accept_old_spellings(cmd, key: str) -> None:
    mapping = DEPRECATED_OPTIONS.get(key)
    if not mapping or getattr(cmd, "_ridelab_aliases", False) or isinstance(cmd, RidelabCommand):
        return
    original = cmd.parse_args

    def parse_args(ctx, args):
        return original(ctx, _rewrite(list(args), mapping, key))

    cmd.parse_args = parse_args
    cmd._ridelab_aliases = True


def _add_quiet(cmd) -> None:
    if hasattr(cmd, "list_commands") or any("--quiet" in p.opts for p in cmd.params):
        return
    cmd.params.append(_quiet_option())


class RidelabCommand(TyperCommand):
    """A command that takes ``--quiet`` and its old option spellings
    (:data:`DEPRECATED_OPTIONS`) in any Typer app (``app.command(NAME, cls=RidelabCommand)``),
    not only under :class:`RidelabGroup`."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        _add_quiet(self)

    def parse_args(self, ctx, args):
        """Old spellings rewritten to the new names (one deprecation line each), then parsed."""
        key = " ".join(ctx.command_path.split()[1:]) or str(self.name)
        mapping = DEPRECATED_OPTIONS.get(key) or DEPRECATED_OPTIONS.get(str(self.name), {})
        return super().parse_args(ctx, _rewrite(list(args), mapping, key) if mapping else args)


# --- help layout ---------------------------------------------------------------------------
def _hide_flag_types(params) -> None:
    for param in params:
        if getattr(param, "is_flag", False) and param.metavar is None:
            param.metavar = ""  # a flag takes no value: no "<bool>" in the help


class RidelabGroup(TyperGroup):
    """A command group listing its commands in :attr:`order` (then any others in the order
    they were added) and showing flags without a value placeholder."""

    #: command names in the order ``--help`` lists them
    order: tuple[str, ...] = ()

    def list_commands(self, ctx) -> list[str]:
        rank = {name: i for i, name in enumerate(self.order)}
        return sorted(super().list_commands(ctx), key=lambda n: rank.get(n, len(rank)))

    def get_command(self, ctx, cmd_name: str):
        cmd = super().get_command(ctx, cmd_name)
        if cmd is not None:
            key = cmd_name if ctx.parent is None else f"{ctx.info_name} {cmd_name}"
            _accept_old_spellings(cmd, key)
            _add_quiet(cmd)
            _hide_flag_types(cmd.get_params(ctx))
            if not cmd.short_help and cmd.help:  # the whole summary line, not cut at 45 chars
                cmd.short_help = cmd.help.strip().split("\n\n")[0]
        return cmd

    def get_params(self, ctx):
        params = super().get_params(ctx)
        _hide_flag_types(params)
        return params
