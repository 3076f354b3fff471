"""The exceptions pardyn raises.

Every exception is a ``PardynError``; those caused by the input (a pose out of reach, a bad
argument, an invalid model) are also ``ValueError``s, a model file that cannot be read an
``OSError`` (``FileNotFoundError`` when it is missing, ``PermissionError`` when it may not be
read), and forward kinematics that does not converge an ``ArithmeticError``. The hierarchy::

    PardynError
    ├── InputError (ValueError)
    ├── ModelError (ValueError)
    ├── ModelFileError (OSError)
    │   ├── ModelFileNotFoundError (FileNotFoundError)
    │   └── ModelFilePermissionError (PermissionError)
    ├── NonFiniteError (ValueError)
    ├── PoseError (ValueError)
    │   ├── UnreachableError
    │   ├── OutsideStrokeError
    │   └── SingularityError
    │       ├── LegSingularityError
    │       ├── PlatformSingularityError
    │       └── EulerSingularityError
    ├── NotConvergedError (ArithmeticError)
    └── IdentificationError (ValueError)
 Each has the attributes ``leg`` (the leg
1..6 it names, or None) and ``row`` (the 0-based row of a batch where it happened, or None for
one state).
"""


class PardynError(Exception):
    """Base of pardyn's exceptions."""

    leg = None
    row = None


class InputError(PardynError, ValueError):
    """An argument has the wrong shape, type or value."""


class ModelError(PardynError, ValueError):
    """The model file is not valid TOML, does not fit the schema, or a parameter is out of range."""


class ModelFileError(PardynError, OSError):
    """The model file cannot be read (``filename`` names it)."""


class ModelFileNotFoundError(ModelFileError, FileNotFoundError):
    """The model file does not exist."""


class ModelFilePermissionError(ModelFileError, PermissionError):
    """The model file may not be read."""


class NonFiniteError(PardynError, ValueError):
    """An input is NaN or infinite, or so large that the computation overflows."""


class PoseError(PardynError, ValueError):
    """The pose cannot be taken or is singular (base of the next five)."""


class UnreachableError(PoseError):
    """A leg's link cannot close it: the pose is out of reach (``leg`` names it)."""


class OutsideStrokeError(PoseError):
    """A leg's actuator coordinate falls outside its stroke (``leg`` names it)."""


class SingularityError(PoseError):
    """The pose is at or next to a singularity (base of the next three)."""


class LegSingularityError(SingularityError):
    """A leg is at a leg (Type-I) singularity (``leg`` names it)."""


class PlatformSingularityError(SingularityError):
    """J_C is ill-conditioned: a platform (Type-II) singularity."""


class EulerSingularityError(SingularityError):
    """theta = ±90°: the Euler-angle representation is singular."""


class NotConvergedError(PardynError, ArithmeticError):
    """Forward kinematics did not converge (the residual is in the message)."""


class IdentificationError(PardynError, ValueError):
    """The log cannot be identified (too few samples, non-uniform sampling, a pose out of reach)."""
