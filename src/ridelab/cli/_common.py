"""Helpers shared by the command modules: one error policy (:func:`guarded`), ``--set``
parsing, progress reporting and the help layout (:class:`RidelabGroup`)."""

from __future__ import annotations

import functools
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

import typer
from typer.core import TyperGroup

from ridelab.errors import ParameterError, ParameterTypeError, RidelabError, ScenarioError

#: help format of every command: click's plain text (Typer's rich/markdown help imports rich,
#: which triples the start-up of ``ridelab --help``)
HELP_MARKUP = None

__all__ = [
    "RidelabGroup",
    "USER_ERRORS",
    "describe_error",
    "fail",
    "guarded",
    "model_from_cli",
    "output_folder",
    "parameter_table",
    "parse_overrides",
    "progress_reporter",
]

#: what bad input, a bad path or a full disk raises; shown as one line, exit code 2
#: (UnicodeDecodeError is a ValueError; ridelab's own errors may also be KeyError/RuntimeError)
USER_ERRORS = (RidelabError, OSError, TypeError, ValueError)
#: exit code of an interrupted command (128 + SIGINT)
EXIT_INTERRUPTED = 130

_TRUE = ("true", "1", "yes", "on")
_FALSE = ("false", "0", "no", "off")


def fail(message: Exception | str) -> NoReturn:
    """Print an error (its message names the parameter, value and rule) and exit with code 2."""
    typer.secho(f"error: {message}", fg=typer.colors.RED, err=True)
    raise typer.Exit(code=2)


def _path_arguments(kwargs: dict) -> list[Path]:
    paths: list[Path] = []
    for value in kwargs.values():
        items = value if isinstance(value, list | tuple) else [value]
        paths.extend(p for p in items if isinstance(p, Path))
    return paths


def describe_error(exc: BaseException, paths: Sequence[Path] = ()) -> str:
    """One line for an error: ridelab's message, or for I/O and decoding errors the file.

    Parameters
    ----------
    exc : Exception
        The error.
    paths : sequence of Path
        The command's path arguments: they name the file of a ``UnicodeDecodeError`` (which
        knows no file) or of an ``OSError`` without a file name (a full disk).
    """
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
    """Decorator for every command: bad input, I/O and decoding errors become one
    ``error: ...`` line with exit code 2 (never a traceback); an interrupt prints its message
    (e.g. how many tasks are done) and exits with code 130."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except (typer.Exit, typer.Abort):
            raise
        except KeyboardInterrupt as exc:
            typer.secho(str(exc) or "interrupted", fg=typer.colors.YELLOW, err=True)
            raise typer.Exit(code=EXIT_INTERRUPTED) from None
        except USER_ERRORS as exc:
            fail(describe_error(exc, _path_arguments(kwargs)))

    return wrapper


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
            f"--set {path}={text!r}: {path} is a switch: expected true/false (or 1/0)"
        )
    try:
        return float(text)
    except ValueError:
        raise ParameterTypeError(
            f"--set {path}={text!r}: expected a number in {unit} (now {current!r})"
        ) from None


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
            raise ParameterError(f"--set {item!r}: expected PATH=VALUE, e.g. body.mass=700")
        if path in changes:
            raise ParameterError(f"--set {path}: given twice ({item!r}); give each path once")
        current = model.get(path)  # UnknownParameterError listing the known names
        changes[path] = _convert(path, text, current, units.get(path, "SI units"))
    return changes


def model_from_cli(preset: str, overrides: list[str] | None = None):
    """A preset with ``--set PATH=VALUE`` overrides (:func:`parse_overrides`)."""
    import ridelab as rl

    model = rl.preset(preset)
    changes = parse_overrides(model, list(overrides or []))
    return model.replace(changes) if changes else model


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


@contextmanager
def progress_reporter(what: str, *, enabled: bool = True) -> Iterator[Callable | None]:
    """``progress(label, done, total)`` for long work: a rich bar on a terminal, plain lines
    (:class:`PlainProgress`) otherwise, None when ``enabled`` is false (``--json``)."""
    if not enabled:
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
            _hide_flag_types(cmd.get_params(ctx))
            if not cmd.short_help and cmd.help:  # the whole summary line, not cut at 45 chars
                cmd.short_help = cmd.help.strip().split("\n\n")[0]
        return cmd

    def get_params(self, ctx):
        params = super().get_params(ctx)
        _hide_flag_types(params)
        return params
