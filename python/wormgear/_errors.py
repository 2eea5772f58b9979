"""The exceptions wormgear raises. Each derives from the built-in it refines, so that code
which catches ValueError (bad input) or ArithmeticError (a blown-up trajectory) keeps
working; `field` names the parameter or option at fault, where there is one."""

from __future__ import annotations


# Made by the native module from the one table of error kinds (each kind is bound to its
# class there), here under their public names.
from ._native import (  # noqa: E402
    DivergenceError,
    InvalidOptionError,
    InvalidParameterError,
    StepBudgetError,
    WormgearError,
)


class MapInterrupted(KeyboardInterrupt):
    """Ctrl-C during `regime_map`: `partial` is the RegimeMap of the columns that finished
    (`complete` False; written to `out` if one was given), so that nothing finished is lost."""

    def __init__(self, partial):
        super().__init__(f"regime map interrupted: {len(partial.columns)} of {partial.spec.columns} columns finished")
        self.partial = partial


class ContinuationInterrupted(KeyboardInterrupt):
    """Ctrl-C during `continuation` or `curves`: `partial` is the Continuation of the orbits
    found so far, or the Curves of the points so far (written to `out` if one was given, its
    run.toml saying `interrupted`)."""

    def __init__(self, partial):
        if hasattr(partial, "orbits"):
            done = f"{partial.orbits} orbits on {len(partial.branches)} branches"
        elif hasattr(partial, "margins"):
            done = "margins"
        else:
            done = f"{len(partial.curves['curve'])} points of curves"
        super().__init__(f"continuation interrupted: {done} so far")
        self.partial = partial


__all__ = [
    "ContinuationInterrupted",
    "MapInterrupted",
    "WormgearError",
    "InvalidParameterError",
    "InvalidOptionError",
    "DivergenceError",
    "StepBudgetError",
]
