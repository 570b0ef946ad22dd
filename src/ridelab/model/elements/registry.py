"""The element registry: every element type, its code, internal states, role and compiled law.

This is the one place that lists the element types. The compiled kernels
(:mod:`ridelab.kernels`) build their code from it, the contract tests run every entry, and the
assembled system (:func:`ridelab.model.assemble`) reads each element's role from it instead of
testing classes.

A *compiled law* is a plain Python function on scalars that numba compiles (the model layer
never imports numba)::

    law(p_0, …, p_{n_params−1}, d, v, ys, vs, z_0, …, z_{n_states−1}) -> (f, ż_0, …)

with the element's parameter row ``p`` (:meth:`Element.parameter_row`), its deflection ``d``
(m) and rate ``v`` (m/s), the sensor port's displacement from equilibrium ``ys`` (m) and
absolute velocity ``vs`` (m/s) — zero for elements without a sensor — and its internal states;
it returns the tension-positive force (N) and the internal-state rates. The element class holds
it (``law = staticmethod(<law>)``) and its vectorized ``force`` / ``state_rate`` evaluate it
(:meth:`~ridelab.model.elements.base.Element.law_values`), so the reference laws and the
compiled kernels run one definition. A piece several laws share (the Spencer MR core, the
Bouc–Wen rate) is a :func:`~ridelab.model.elements.scalar.scalar_helper` the laws call.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass

from ridelab.errors import ModelError
from ridelab.model.elements.actuator import Actuator, ClippedOptimalDamper, LaggedActuator
from ridelab.model.elements.base import Element
from ridelab.model.elements.boucwen import BoucWenSpring
from ridelab.model.elements.control import PIDActuator, SemiActiveDamper, SemiActiveMRDamper
from ridelab.model.elements.linear import LinearSpringDamper
from ridelab.model.elements.mr import SpencerMRDamper
from ridelab.model.elements.polynomial import CubicSpringDamper, PolynomialDamper, PolynomialSpring
from ridelab.model.elements.scalar import law_source
from ridelab.model.elements.tyre import Tyre

__all__ = ["ElementKind", "ELEMENT_KINDS", "kind_of"]

#: arguments of every law between the parameters and the internal states
_KINEMATIC_ARGS = ("d", "v", "ys", "vs")


@dataclass(frozen=True)
class ElementKind:
    """One registered element type.

    Attributes
    ----------
    cls : type
        The element class; its ``law`` is the compiled law (module docstring).
    """

    cls: type[Element]

    @property
    def law(self) -> Callable:
        """The compiled law (``cls.law``)."""
        return self.cls.law

    @property
    def source(self) -> str:
        """Source of the compiled law and of the shared scalar helpers it calls (what a cache
        of compiled code must hash)."""
        return law_source(self.law)

    @property
    def code(self) -> int:
        """Type code (``cls.type_code``), unique over the registry."""
        return self.cls.type_code

    @property
    def n_states(self) -> int:
        """Number of internal states."""
        return self.cls.n_states

    @property
    def control(self) -> bool:
        """Whether the law reads a sensor port (``ys``, ``vs``)."""
        return self.cls.control

    @property
    def n_params(self) -> int:
        """Length of the parameter row the law reads."""
        return len(inspect.signature(self.law).parameters) - 4 - self.n_states

    @property
    def name(self) -> str:
        """Class name, e.g. ``"BoucWenSpring"``."""
        return self.cls.__name__


ELEMENT_KINDS: tuple[ElementKind, ...] = (
    ElementKind(LinearSpringDamper),
    ElementKind(PolynomialSpring),
    ElementKind(PolynomialDamper),
    ElementKind(Tyre),
    ElementKind(BoucWenSpring),
    ElementKind(CubicSpringDamper),
    ElementKind(SpencerMRDamper),
    ElementKind(SemiActiveDamper),
    ElementKind(PIDActuator),
    ElementKind(SemiActiveMRDamper),
    ElementKind(Actuator),
    ElementKind(LaggedActuator),
    ElementKind(ClippedOptimalDamper),
)

_BY_CLASS = {k.cls: k for k in ELEMENT_KINDS}


def _check_registry() -> None:
    codes = [k.code for k in ELEMENT_KINDS]
    if len(set(codes)) != len(codes):  # pragma: no cover - a programming error
        raise RuntimeError(f"element registry: duplicate type codes {codes}")
    for k in ELEMENT_KINDS:
        names = list(inspect.signature(k.law).parameters)
        kin = names[k.n_params : k.n_params + 4]
        if tuple(kin) != _KINEMATIC_ARGS:  # pragma: no cover - a programming error
            raise RuntimeError(f"element registry: law of {k.name} must take {_KINEMATIC_ARGS}")


_check_registry()


def kind_of(element: Element) -> ElementKind:
    """The registry entry of an element (raises :class:`ModelError` for an unregistered type).

    Parameters
    ----------
    element : Element
        An element of a registered type (the exact class, not a subclass).
    """
    try:
        return _BY_CLASS[type(element)]
    except KeyError:
        raise ModelError(
            f"element {getattr(element, 'name', element)!r} ({type(element).__name__}) is not a "
            f"registered element type (known: {', '.join(k.name for k in ELEMENT_KINDS)})"
        ) from None
