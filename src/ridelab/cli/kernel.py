"""``ridelab kernel``: the compiled kernel generated for a preset's structure — its cache key,
the file in the kernel cache, what the structure bakes in, and (``--show``) the source.
Wire it with ``register(app)``."""

from __future__ import annotations

import json

import typer

from ridelab.cli._common import guarded, model_from_cli

__all__ = ["register", "kernel_cmd", "kernel_report"]


def kernel_report(system) -> dict:
    """What the kernel of an assembled system is: key, cached file, structure summary.

    Parameters
    ----------
    system : AssembledSystem
        The system (:func:`ridelab.assemble`).

    Returns
    -------
    dict
        ``key``, ``file``, ``n_dof``, ``n_road``, ``n_x``, ``elements`` (name, type, internal
        states), ``general_coefficients`` (port coefficients read from the parameter vector:
        neither 0 nor ±1, which are baked into the code), ``variable_mass_dofs``,
        ``parameters`` (length of the parameter vector) and ``source_lines``.
    """
    kernel = system.kernel
    s = kernel.structure
    path = kernel.module.__file__
    with open(path, encoding="utf-8") as fh:
        n_lines = sum(1 for _ in fh)
    return {
        "model": system.model.name,
        "key": kernel.key,
        "file": str(path),
        "n_dof": s.n_dof,
        "n_road": s.n_road,
        "n_x": s.n_x,
        "elements": [
            {"name": el.name, "type": type(el).__name__, "internal_states": n}
            for el, n in zip(system.model.elements, s.n_states, strict=True)
        ],
        "general_coefficients": len(s.general_coefficients()),
        "variable_mass_dofs": [system.dof_names[i] for i in s.variable_mass],
        "parameters": int(kernel.pv.size),
        "source_lines": n_lines,
    }


def kernel_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    speed: float = typer.Option(
        20.0, help="Vehicle speed, m/s (20 everywhere; as rl.assemble: values, not structure)."
    ),
    show: bool = typer.Option(False, "--show", help="Print the generated source."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    """The compiled kernel of a preset: cache key, file and structure.

    `--show` prints the generated numba source (one module per structure, shared by every
    parameter value)."""
    import ridelab as rl

    model = model_from_cli(preset, set_)
    system = rl.assemble(model, speed=speed, require_stable=False)
    report = kernel_report(system)
    if show:
        with open(report["file"], encoding="utf-8") as fh:
            typer.echo(fh.read(), nl=False)
        return
    if as_json:
        typer.echo(json.dumps(report, indent=2))
        return
    typer.echo(f"{report['model']}: kernel {report['key']}")
    typer.echo(f"  file: {report['file']} ({report['source_lines']} lines)")
    typer.echo(
        f"  {report['n_dof']} DOFs, {report['n_road']} road inputs, {report['n_x']} states, "
        f"{report['parameters']} parameters"
    )
    for el in report["elements"]:
        extra = f", {el['internal_states']} internal states" if el["internal_states"] else ""
        typer.echo(f"  element {el['name']}: {el['type']}{extra}")
    typer.echo(
        f"  {report['general_coefficients']} port coefficients read from the parameter vector "
        "(0 and ±1 are baked into the code)"
    )
    if report["variable_mass_dofs"]:
        typer.echo(f"  displacement-dependent inertia: {', '.join(report['variable_mass_dofs'])}")


def register(app: typer.Typer) -> None:
    """Add ``kernel`` to a Typer app."""
    app.command("kernel")(guarded(kernel_cmd))
