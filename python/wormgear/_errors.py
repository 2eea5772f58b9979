"""The exceptions wormgear raises. Each derives from the built-in it refines, so that code
which catches ValueError (bad input) or ArithmeticError (a blown-up trajectory) keeps
working; `field` names the parameter or option at fault, where there is one."""

from __future__ import annotations


class WormgearError(Exception):
    """Base class of every wormgear error."""

    field: str | None = None


class InvalidParameterError(WormgearError, ValueError):
    """A parameter out of its range, an unknown name, or a combination the model cannot
    integrate. `field` is the parameter's name."""


class InvalidOptionError(WormgearError, ValueError):
    """A solver, settling or grid option out of range. `field` is the option's name."""


class DivergenceError(WormgearError, ArithmeticError):
    """The trajectory left every physical bound, or the step size underflowed."""


class StepBudgetError(WormgearError, RuntimeError):
    """The solver's step budget ran out: the motion is not resolvable at the tolerance."""


class MapInterrupted(KeyboardInterrupt):
    """Ctrl-C during `regime_map`: `partial` is the RegimeMap of the columns that finished
    (`complete` False; written to `out` if one was given), so that nothing finished is lost."""

    def __init__(self, partial):
        super().__init__(f"regime map interrupted: {len(partial.columns)} of {partial.spec.columns} columns finished")
        self.partial = partial


__all__ = [
    "MapInterrupted",
    "WormgearError",
    "InvalidParameterError",
    "InvalidOptionError",
    "DivergenceError",
    "StepBudgetError",
]
