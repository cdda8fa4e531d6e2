"""Type stubs of the Rust extension ``tendon_env._core`` (rust/tendon-py). Users normally go
through the Gymnasium environments and ``tendon_env.control``; this module is the thin layer
they stand on. All arrays are fresh float64 (uint8 for frames); units are SI."""

from typing import Final

import numpy as np
import numpy.typing as npt

__version__: Final[str]
JOINT_LAWS: Final[list[str]]
CARTESIAN_LAWS: Final[list[str]]
PLANTS: Final[list[str]]

F64 = npt.NDArray[np.float64]

class Snapshot:
    """A saved simulation state (``Sim.snapshot``)."""

class Sim:
    """One simulated finger: tendon-core's controller at 1 kHz driving a plant.

    Args:
        params_json: JSON of tendon-sim ``SimParams`` (missing keys default; unknown keys raise
            ``ConfigError`` naming them).
        randomization_json: JSON of ``RandomizationParams`` used by ``reset(seed)``.
        law_kind: ``"joint"`` or ``"cartesian"``.
        law: a name from ``JOINT_LAWS`` / ``CARTESIAN_LAWS``.
        plant: ``"rapier"``, ``"paper_free"`` or ``"paper_clamped"``.

    Raises:
        ConfigError: invalid parameters or names.
    """

    def __init__(self, params_json: str = "{}", randomization_json: str = "{}", law_kind: str = "cartesian", law: str = "generic", plant: str = "rapier") -> None: ...
    @property
    def tendons(self) -> int:
        """Number of tendons m."""
    @property
    def ticks_per_step(self) -> int:
        """Control ticks per ``step``."""
    @property
    def control_dt_s(self) -> float:
        """Control tick [s]."""
    def params_json(self) -> str:
        """The current episode's full parameters as JSON."""
    def episode_json(self) -> str:
        """The current episode (object, stiffness scale, pretension, radii scale) as JSON."""
    def reset(self, seed: int) -> None:
        """Resets to the episode the Rust randomiser draws from ``seed``."""
    def reset_with(self, episode_json: str) -> None:
        """Resets to an explicit episode. Raises ConfigError for invalid values."""
    def set_support(self, enabled: bool) -> None:
        """Withdraws (False) or restores (True) the support under the object."""
    def step(self, targets: F64, record: bool = False) -> tuple[F64, F64, dict[str, np.ndarray] | None]:
        """One policy step (``ticks_per_step`` control ticks), GIL released.

        Args:
            targets: Cartesian laws: x_d, ẋ_d, f_d (9 values, m, m/s, N); joint laws: q_d, q̇_d,
                τ_d (12 values, rad, rad/s, N·m). Palm frame.
            record: also return every tick (``tick_q``, ``tick_tau``, ``tick_tendon_forces``,
                ``tick_tip_position``, ``tick_tip_force``, ``tick_motor_torques``,
                ``tick_tendon_range``, ``tick_torque_scaled``).

        Returns:
            (readouts in ``readout_layout(tendons)``, summary in ``step_fields()``, trace or None).

        Raises:
            ValueError: wrong length or non-finite targets.
            SimulationError: the simulation diverged (then only ``reset`` continues).
        """
    def readouts(self) -> F64:
        """The current readouts (flat, ``readout_layout(tendons)``)."""
    def render(self, width: int, height: int) -> npt.NDArray[np.uint8]:
        """An RGB frame (height, width, 3) of the rapier scene. ConfigError on paper plants."""
    def snapshot(self) -> Snapshot:
        """Saves the whole state."""
    def restore(self, snapshot: Snapshot) -> None:
        """Restores a saved state; stepping continues bit-identically."""

def readout_layout(tendons: int) -> dict[str, tuple[int, int]]:
    """Name → (start, stop) of each field of the flat readouts."""

def step_fields() -> list[str]:
    """Names of the step summary entries."""

def routing_matrix(params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def pretension(params_json: str = "{}") -> F64: ...
def forward_kinematics(q: F64, params_json: str = "{}") -> F64: ...
def jacobian(q: F64, params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def jacobian_pinv(q: F64, params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def tendon_forces_9(tau_c: F64, params_json: str = "{}") -> F64: ...
def distribute(tau_c: F64, params_json: str = "{}") -> tuple[F64, bool]: ...
def joint_law(law: str, tau_d: F64, tau_dq: F64, tau: F64, params_json: str = "{}") -> F64: ...
def position_17(tau_d: F64, tau_dq: F64, params_json: str = "{}") -> F64: ...
def generic_21(tau_d: F64, tau_dq: F64, params_json: str = "{}") -> F64: ...
def cartesian_law(law: str, q: F64, f_d: F64, f_dx: F64, f: F64 | None = None, tau: F64 | None = None, q_d: F64 | None = None, params_json: str = "{}") -> F64: ...
def combined_force_28(q: F64, f_d: F64, f_dx: F64, params_json: str = "{}") -> F64: ...

class Batch:
    """N independent simulations of one configuration, stepped by one call on a rayon pool
    (GIL released), bit-identical to N ``Sim`` on any number of threads.

    Args:
        num_envs: N ≥ 1.
        num_threads: pool size (0: all cores).
        params_json, randomization_json, law_kind, law, plant: as for ``Sim``.
    """

    def __init__(self, num_envs: int, num_threads: int = 0, params_json: str = "{}", randomization_json: str = "{}", law_kind: str = "cartesian", law: str = "generic", plant: str = "rapier") -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int: ...
    @property
    def tendons(self) -> int: ...
    @property
    def readout_len(self) -> int: ...
    def reset_with(self, i: int, episode_json: str) -> None:
        """Resets env i to an explicit episode."""
    def set_support(self, i: int, enabled: bool) -> None:
        """Withdraws (False) or restores (True) env i's support."""
    def step(self, targets: npt.NDArray[np.float64], active: npt.NDArray[np.bool_], readouts: npt.NDArray[np.float64], summaries: npt.NDArray[np.float64]) -> list[tuple[int, Exception]]:
        """Steps the envs with ``active[i]`` (targets row i, (N, 9) or (N, 12)), writing rows of the
        caller-owned ``readouts`` (N × readout_len) and ``summaries`` (N × 5) in place.

        Returns:
            (index, exception) for every env whose step failed (its readouts: last valid state).
        """
    def readouts_into(self, readouts: npt.NDArray[np.float64]) -> None:
        """Writes every env's current readouts into ``readouts`` (N × readout_len)."""
    def render(self, i: int, width: int, height: int) -> npt.NDArray[np.uint8]:
        """An RGB frame of env i."""
