"""Type stubs of the extension module (SI units: m, kg, s, rad, N; 6-RUS actuators in rad, N·m).

A state argument is array-like of shape (6,) (one state) or (N, 6) (many, run in parallel
without the GIL); results have the matching shape.
"""

from typing import Any, Optional, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike
Rating = Union[float, Sequence[float]]

__version__: str

class Model:
    """A validated, immutable manipulator model."""

    @staticmethod
    def load(source: str) -> Model:
        """`"preset:NAME"` or the path of a TOML model file."""
    @staticmethod
    def from_file(path: str) -> Model: ...
    @staticmethod
    def from_toml(text: str) -> Model: ...
    @staticmethod
    def preset(name: str) -> Model:
        """`rcid`, `hexaglide`, `gough-stewart` or `servo-hexapod`."""
    def to_toml(self) -> str:
        """The complete model file; `Model.from_toml` reads it back."""
    @property
    def spec(self) -> dict[str, Any]:
        """The model file's content as a dict."""
    @property
    def kind(self) -> str:
        """`"6-PUS"`, `"6-UPS"` or `"6-RUS"`."""
    @property
    def leg_spin(self) -> str:
        """`"exact"` (the spin the universal joints impose) or `"none"` (the paper's eq. 64)."""
    @property
    def joint_axes(self) -> Array:
        """The first axis of each leg's universal joint at home, in {B}, shape (6, 3)."""
    @property
    def coordinate_unit(self) -> str: ...
    @property
    def force_unit(self) -> str: ...
    @property
    def home_pose(self) -> Array:
        """[x, y, z, ψ, θ, φ] (m, rad), shape (6,)."""
    @property
    def strokes(self) -> Array:
        """[q_min, q_max] per actuator, shape (6, 2)."""
    @property
    def base_points(self) -> Array:
        """Base joint points in {B}, m, shape (6, 3)."""
    @property
    def platform_points(self) -> Array:
        """Platform joint points in {P}, m, shape (6, 3)."""
    @property
    def gravity(self) -> Array:
        """g in {B}, m/s², shape (3,)."""
    @property
    def moving_mass(self) -> float:
        """kg."""
    @property
    def characteristic_length(self) -> float:
        """ℓ, m."""
    @property
    def workspace(self) -> Optional[tuple[float, float]]:
        """The task workspace (radius m, angle rad)."""
    @property
    def has_friction(self) -> bool: ...
    @property
    def groups(self) -> list[str]:
        """The leg body groups, as the breakdown names them."""
    def with_gravity(self, g: Sequence[float]) -> Model: ...
    def with_design(self, **parameters: float) -> Model:
        """base_radius, platform_radius, link_length (factors); base_half_angle,
        platform_half_angle, rail_inclination (rad)."""
    def __eq__(self, other: object) -> bool: ...

def presets() -> list[str]: ...
def inverse_kinematics(model: Model, x: ArrayLike) -> Array:
    """q (m, or rad for 6-RUS) of poses x."""
def forward_kinematics(
    model: Model, q: ArrayLike, guess: Optional[ArrayLike] = None, tolerance: float = 1e-12, max_iterations: int = 50
) -> Array:
    """The pose with actuator coordinates q, by Newton from `guess` (default home)."""

class AssemblyModes(TypedDict):
    x: Array
    branch_ok: npt.NDArray[np.bool_]
    condition: Array
    residual: Array

def assembly_modes(model: Model, q: Sequence[float]) -> AssemblyModes:
    """Every real assembly mode at actuator coordinates q (shape (6,))."""
def jacobians(model: Model, x: ArrayLike) -> tuple[Array, Array]:
    """(J_C, J_E): q̇ = J_C [v; ω] = J_E ẋ; (6, 6) each or (N, 6, 6)."""
@overload
def inverse_dynamics(
    model: Model, x: ArrayLike, x_dot: ArrayLike, x_ddot: ArrayLike, wrench: Optional[ArrayLike] = None,
    breakdown: bool = False, out: Optional[Array] = None,
) -> Array: ...
@overload
def inverse_dynamics(
    model: Model, x: ArrayLike, x_dot: ArrayLike, x_ddot: ArrayLike, wrench: Optional[ArrayLike] = None,
    *, breakdown: bool, out: None = None,
) -> Union[Array, dict[str, Array]]: ...
def forward_dynamics(
    model: Model, x: ArrayLike, x_dot: ArrayLike, tau: ArrayLike, wrench: Optional[ArrayLike] = None,
    out: Optional[Array] = None,
) -> Array:
    """ẍ (m/s², rad/s²) under actuator forces tau."""

class Simulation(TypedDict):
    t: Array
    x: Array
    x_dot: Array
    x_ref: Array
    tau: Array
    q: Array
    q_dot: Array
    wrench: Array
    stop: Optional[str]
    controller: str

def simulate(
    model: Model, t: ArrayLike, x: ArrayLike, x_dot: Optional[ArrayLike] = None, x_ddot: Optional[ArrayLike] = None,
    *, controller: str = "computed-torque", kp: Optional[float] = None, kd: Optional[float] = None,
    stiffness: Optional[float] = None, damping: Optional[float] = None, mass: Optional[float] = None,
    plant: Optional[Model] = None, duration: Optional[float] = None, rate: float = 1000.0, integrator: str = "rk4",
    step: Optional[float] = None, rtol: float = 1e-8, force_limit: Optional[float] = None,
) -> Simulation:
    """The closed loop along a tabulated trajectory."""
def simulate_forces(
    model: Model, t: ArrayLike, tau: ArrayLike, x0: Optional[Sequence[float]] = None,
    x_dot0: Optional[Sequence[float]] = None, *, duration: Optional[float] = None, rate: float = 1000.0,
    integrator: str = "rk4", step: Optional[float] = None, rtol: float = 1e-8,
) -> Simulation:
    """A force history replayed open loop."""
def conditioning(model: Model, x: ArrayLike) -> dict[str, Any]:
    """condition, line_condition, leg_measure, characteristic_length."""
def capability(
    model: Model, x: ArrayLike, force_limit: Optional[Rating] = None, speed_limit: Optional[Rating] = None,
    resolution: Optional[Rating] = None, hold_weight: bool = False,
) -> dict[str, Any]:
    """Worst-direction force, moment, speeds (with direction and leg) and resolution errors;
    with hold_weight, force and moment after holding the robot's weight, and payload (kg).
    A rating not given is the model file's [limits] value, if any."""
def workspace(
    model: Model, cells: float = 20000.0, orientation: Optional[Sequence[float]] = None, tilt: Optional[float] = None,
    max_condition: float = 1e3, strokes: bool = True, force_limit: Optional[Rating] = None,
    speed_limit: Optional[Rating] = None, hold_weight: bool = False,
) -> dict[str, Any]:
    """volume, volume_bound (m³), step (m), points (M, 3), condition (M,); with ratings the
    worst-direction force, moment, speed, angular_speed (M,) per point (and with hold_weight,
    payload (M,) kg). A rating not given is the model file's [limits] value, if any."""
def design_metrics(
    model: Model, cells: float = 20000.0, max_condition: float = 1e3, force_limit: Optional[Rating] = None
) -> dict[str, float]:
    """volume, volume_bound, condition_home, condition_worst[, force_min]; force_limit by
    default the model file's [limits] force."""
def parameter_names(model: Model) -> list[str]: ...
def parameters(model: Model) -> Array:
    """The standard parameters π."""
def with_parameters(model: Model, pi: Sequence[float]) -> Model: ...
def regressor(model: Model, x: ArrayLike, x_dot: ArrayLike, x_ddot: ArrayLike) -> Array:
    """Y with τ = Y π; (6, P) or (N, 6, P)."""
def excite(
    model: Model, *, period: float = 10.0, harmonics: int = 5, periods: int = 2, amplitude: float = 0.8,
    speed_limit: Optional[float] = None, force_limit: Optional[float] = None, candidates: int = 100, seed: int = 1,
    rate: float = 1000.0, allow_large: bool = False,
) -> dict[str, Any]:
    """An exciting trajectory (t, x, x_dot, x_ddot at `rate` Hz) and its condition number."""
def identify(
    model: Model, t: Sequence[float], q: ArrayLike, tau: ArrayLike, wrench: Optional[ArrayLike] = None, *,
    forces: str = "held", cutoff: float = 20.0, order: int = 4,
) -> dict[str, Any]:
    """The identified model and its parameters from a robot's log."""
def rust_batch_seconds(model: Model, x: ArrayLike, x_dot: ArrayLike, x_ddot: ArrayLike, rounds: int) -> float: ...
def rust_single_seconds(model: Model, x: ArrayLike, x_dot: ArrayLike, x_ddot: ArrayLike, calls: int) -> float: ...
