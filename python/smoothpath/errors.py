"""The exceptions of :mod:`smoothpath`.

Every error the library reports is a :class:`Error`, which is a :class:`ValueError`
(bad input is what the library refuses). The message is the library's own: it names the
file, parameter or point and the value.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional


class Error(ValueError):
    """Base class of every smoothpath error."""


class MapError(Error):
    """A map that cannot be read: a missing or malformed file, a bag without the map
    topic, a map over the cell cap. The message names the file."""


class ParamError(Error):
    """A parameter out of range or of the wrong kind.

    Attributes: ``name`` (the keyword), ``value`` (as text), ``reason``.
    """

    name: str
    value: str
    reason: str


class PlanError(Error):
    """A query that gave no plan.

    Attributes: ``termination`` (``"iterations"``, ``"time"``, ``"nodes"``,
    ``"expansions"`` or ``"failed"``) and ``failure`` (the ``plan --json`` record's
    ``failure`` object, a dict).
    """

    termination: str
    failure: Dict[str, Any]


class BlockedEnd(PlanError):
    """The start or goal is outside the map, inside an inflated obstacle, or (safety
    pipeline) has no heading at which the footprint keeps the required distance."""


class NoPath(PlanError):
    """No path was found: proven (the SE(2) search exhausted its reachable poses, or
    Theta* found the ends unconnected) or, for :class:`BudgetExhausted`, within a budget."""


class BudgetExhausted(NoPath):
    """A planning budget ran out. ``budget`` names it (``"iterations"``, ``"time"``,
    ``"nodes"``, ``"expansions"``) and the numbers are attributes: ``iterations``,
    ``seconds``, ``nodes`` or ``expansions``. Raise the matching Planner keyword
    (``max_iterations``, ``time_limit``, ``max_nodes``)."""

    budget: str


class Unsafe(PlanError):
    """No plan keeps the safety distance for the controller that drives.

    ``reason`` says why; ``primary`` and ``fallback`` are the causes (each a
    :class:`PlanError` or None) of the disc-based rounds and of the SE(2) fallback."""

    reason: str
    primary: Optional[PlanError]
    fallback: Optional[PlanError]


class SimError(Error):
    """A path the simulation cannot drive: empty, not finite, off the map, or with
    headings that do not match its points."""


class BatchError(Error):
    """An experiment that could not run or write its result set."""


class LimitsBroken(Error):
    """A run broke a limit of :meth:`Run.check`. ``violations`` lists each as a dict
    (``limit``, ``path``, ``value``, ``required``)."""

    violations: List[Dict[str, Any]]


class InternalError(Error):
    """A bug in smoothpath (a Rust panic, caught before it reached Python). Please
    report it with the call that raised it."""


__all__ = [
    "Error",
    "MapError",
    "ParamError",
    "PlanError",
    "BlockedEnd",
    "NoPath",
    "BudgetExhausted",
    "Unsafe",
    "SimError",
    "BatchError",
    "LimitsBroken",
    "InternalError",
]
