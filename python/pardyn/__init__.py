"""pardyn: exact kinematics and dynamics of 6-dof parallel manipulators.

Every leg type of the family (6-PUS such as the RCID and the Hexaglide, the Gough–Stewart 6-UPS,
the servo 6-RUS) with numpy arrays in and out, in SI units (m, kg, s, rad, N; N·m and rad for
6-RUS actuators). A state is an array of shape (6,); many states are (N, 6) arrays and run in
parallel in Rust with the GIL released.

    >>> import numpy as np, pardyn
    >>> model = pardyn.Model.preset("rcid")
    >>> x = model.home_pose
    >>> tau = pardyn.inverse_dynamics(model, x, np.zeros(6), np.zeros(6))

Poses are x = [x, y, z, psi, theta, phi]: the position of the platform centre P in the base
frame {B} and the Z-Y-X Euler angles of the platform frame {P}.
"""

from . import errors
from ._pardyn import (
    Model,
    __version__,
    assembly_modes,
    capability,
    conditioning,
    design_metrics,
    excite,
    forward_dynamics,
    forward_kinematics,
    identify,
    inverse_dynamics,
    inverse_kinematics,
    jacobians,
    parameter_names,
    parameters,
    presets,
    regressor,
    simulate,
    simulate_forces,
    with_parameters,
    workspace,
)
from .errors import (
    EulerSingularityError,
    IdentificationError,
    InputError,
    LegSingularityError,
    ModelError,
    ModelFileError,
    ModelFileNotFoundError,
    ModelFilePermissionError,
    NonFiniteError,
    NotConvergedError,
    OutsideStrokeError,
    PardynError,
    PlatformSingularityError,
    PoseError,
    SingularityError,
    UnreachableError,
)

__all__ = [
    "Model",
    "__version__",
    "assembly_modes",
    "capability",
    "conditioning",
    "design_metrics",
    "errors",
    "excite",
    "forward_dynamics",
    "forward_kinematics",
    "identify",
    "inverse_dynamics",
    "inverse_kinematics",
    "jacobians",
    "parameter_names",
    "parameters",
    "presets",
    "regressor",
    "simulate",
    "simulate_forces",
    "with_parameters",
    "workspace",
    "EulerSingularityError",
    "IdentificationError",
    "InputError",
    "LegSingularityError",
    "ModelError",
    "ModelFileError",
    "ModelFileNotFoundError",
    "ModelFilePermissionError",
    "NonFiniteError",
    "NotConvergedError",
    "OutsideStrokeError",
    "PardynError",
    "PlatformSingularityError",
    "PoseError",
    "SingularityError",
    "UnreachableError",
]
