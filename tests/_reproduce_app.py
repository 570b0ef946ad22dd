"""A Typer app with only ``reproduce`` and ``spectrum`` registered (what the lead wires into
``ridelab``), for the command tests of tests/spectral and tests/studies."""

from __future__ import annotations

import typer

from ridelab.cli.reproduce import register


def reproduce_app() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """test app"""

    register(app)
    return app
