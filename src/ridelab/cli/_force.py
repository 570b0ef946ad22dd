"""``--force``: the command-line way past the cost guards (:mod:`ridelab.guards`).

Every command that runs an analysis takes ``force: Force = False`` and runs its work inside
``with forcing(force):`` — :func:`ridelab.guards.allow_costly`, so the analyses it calls skip
their refusals without a ``force`` keyword of their own. Without ``--force`` a refused request
exits with code 2 and one line giving the estimate, the limit and the ways to raise it.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Annotated

import typer

from ridelab.guards import allow_costly

__all__ = ["FORCE_HELP", "Force", "forcing"]

FORCE_HELP = ("Run even when the estimated memory or run time exceeds the limit "
              "(RIDELAB_MEMORY_LIMIT, default a quarter of the physical memory; "
              "RIDELAB_TIME_LIMIT, default 1800 s).")  # fmt: skip

#: the ``--force`` option of a command (False by default)
Force = Annotated[bool, typer.Option("--force", help=FORCE_HELP)]


def forcing(force: bool) -> AbstractContextManager[None]:
    """The context the command's work runs in: the guards lifted when ``force`` is set.

    Parameters
    ----------
    force : bool
        The value of ``--force``.
    """
    return allow_costly(bool(force))
