"""Helpers shared by the command modules."""

from __future__ import annotations

import typer

__all__ = ["fail", "model_from_cli"]


def fail(exc: Exception) -> None:
    """Print an error (its message names the parameter, value and rule) and exit with code 2."""
    typer.secho(f"error: {exc}", fg=typer.colors.RED, err=True)
    raise typer.Exit(code=2)


def model_from_cli(preset: str, overrides: list[str]):
    """A preset with ``--set PATH=VALUE`` overrides (``true``/``false`` for switches)."""
    import ridelab as rl

    model = rl.preset(preset)
    changes = {}
    for item in overrides:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected PATH=VALUE, e.g. body.mass=700")
        path, value = item.split("=", 1)
        v = value.strip()
        changes[path.strip()] = v.lower() == "true" if v.lower() in ("true", "false") else float(v)
    return model.replace(changes) if changes else model
