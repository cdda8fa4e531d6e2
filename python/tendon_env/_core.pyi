"""Type stubs of the Rust extension ``tendon_env._core`` (rust/tendon-py). Users normally go
through the Gymnasium environments and ``tendon_env.control``; this module is the thin layer
they stand on. All arrays are fresh float64 (uint8 for frames); units are SI."""

from typing import Any, Final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, final

__all__ = [
    "BODIES",
    "CARTESIAN_LAWS",
    "CPU_LEVEL",
    "JOINT_LAWS",
    "PINCH_GROUPS",
    "PLANTS",
    "Pinch",
    "PinchSpec",
    "PinchVector",
    "Research",
    "Sim",
    "Snapshot",
    "__version__",
    "cartesian_law",
    "combined_force_28",
    "distribute",
    "forward_kinematics",
    "generic_21",
    "jacobian",
    "jacobian_pinv",
    "joint_law",
    "position_17",
    "pinch_tier_overrides",
    "pinch_tiers",
    "pinch_without_overrides",
    "pretension",
    "readout_layout",
    "routing_matrix",
    "scene_builds",
    "step_fields",
    "tendon_forces_9",
]

__version__: Final[str]
JOINT_LAWS: Final[list[str]]
CARTESIAN_LAWS: Final[list[str]]
PLANTS: Final[list[str]]
#: The condition groups that the ``hard`` tier combines (each a tier of its own).
PINCH_GROUPS: Final[list[str]]
#: The scene's bodies, in the order of ``bodies()`` and the rows of ``body_poses()``.
BODIES: Final[list[str]]
#: The x86-64 level the extension was compiled for: ``x86-64-v4``, ``x86-64-v3`` or ``x86-64``.
CPU_LEVEL: Final[str]

_F64 = npt.NDArray[np.float64]

@final
class Snapshot:
    """A saved simulation state (``Sim.snapshot``)."""

@final
class Sim:
    """One simulated finger: tendon-core's controller at 1 kHz driving a plant.

    Args:
        params_json: JSON of tendon-sim ``SimParams`` (missing keys default; unknown keys raise
            ``ConfigError`` naming them).
        law_kind: ``"joint"`` or ``"cartesian"``.
        law: a name from ``JOINT_LAWS`` / ``CARTESIAN_LAWS``.
        plant: ``"rapier"``, ``"paper_free"`` or ``"paper_clamped"``.

    Raises:
        ConfigError: invalid parameters or names.
    """

    def __new__(
        cls,
        params_json: str = "{}",
        law_kind: str = "cartesian",
        law: str = "generic",
        plant: str = "rapier",
    ) -> Self: ...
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
        """The current scene's full parameters as JSON."""
    def scene_json(self) -> str:
        """The current scene (``EpisodeScene``: object, thumb pad, tendon stiffness scale,
        pretension, radii scale, plant error) as JSON."""
    def reset(self) -> None:
        """Resets to the nominal scene."""
    def reset_with(self, scene_json: str) -> None:
        """Resets to an explicit scene (JSON of ``EpisodeScene``). Raises ConfigError for invalid values."""
    def set_support(self, enabled: bool) -> None:
        """Withdraws (False) or restores (True) the support under the object."""
    def step(self, targets: _F64, record: bool = False) -> tuple[_F64, _F64, dict[str, np.ndarray] | None]:
        """One policy step (``ticks_per_step`` control ticks), GIL released.

        Args:
            targets: Cartesian laws: x_d, ẋ_d, f_d (9 values, m, m/s, N); joint laws: q_d, q̇_d,
                τ_d (12 values, rad, rad/s, N·m). Palm frame.
            record: also return every tick (``tick_q``, ``tick_tau``, ``tick_tendon_forces``,
                ``tick_tip_position``, ``tick_tip_force``, ``tick_body_poses`` (T×bodies×7),
                ``tick_motor_torques``, ``tick_tendon_range``, ``tick_torque_scaled``).

        Returns:
            (readouts in ``readout_layout(tendons)``, summary in ``step_fields()``, trace or None).

        Raises:
            ValueError: wrong length or non-finite targets.
            SimulationError: the simulation diverged (then only ``reset`` continues).
        """
    def bodies(self) -> list[dict[str, Any]]:
        """The scene's bodies in ``BODIES`` order: ``name``, ``shape`` (``frame``, ``ball``,
        ``cuboid``, ``capsule``, ``cylinder``) with its sizes in the body's frame [m]
        (``radius_m``, ``half_extents_m``, ``a_m``/``b_m``, ``half_height_m``; a cylinder's axis
        is its y), ``colour`` (RGB, the renderer's). Empty on the paper plants."""
    def body_poses(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """(n, 7) poses of the bodies — position [m], unit quaternion (w, x, y, z), palm frame —
        and (n,) whether each takes part in the simulation (a withdrawn support does not)."""
    def readouts(self) -> _F64:
        """The current readouts (flat, ``readout_layout(tendons)``)."""
    def render(self, width: int, height: int) -> npt.NDArray[np.uint8]:
        """An RGB frame (height, width, 3) of the rapier scene. ConfigError on paper plants."""
    def snapshot(self) -> Snapshot:
        """Saves the whole state."""
    def restore(self, snapshot: Snapshot) -> None:
        """Restores a saved state; stepping continues bit-identically."""
    def snapshot_bytes(self) -> bytes:
        """The whole state as versioned bytes (``pickle`` and ``copy`` use them)."""
    @staticmethod
    def from_snapshot_bytes(data: bytes) -> Sim:
        """An object from ``snapshot_bytes()``; it continues bit-identically. ``ConfigError``
        for bytes of another format version or another kind of object."""

def readout_layout(tendons: int) -> dict[str, tuple[int, int]]:
    """Name → (start, stop) of each field of the flat readouts."""

def step_fields() -> list[str]:
    """Names of the step summary entries."""

def pinch_tiers() -> list[tuple[str, str]]:
    """The benchmark tiers of the pinch task: (name, description), easiest first."""

def pinch_tier_overrides(name: str, sim_params: Any = None) -> dict[str, Any]:
    """The keyword arguments that turn the default pinch task into tier ``name``."""

def pinch_without_overrides(group: str) -> dict[str, Any]:
    """The keyword arguments that turn ``hard`` into ``hard`` without condition group ``group``
    (one of ``PINCH_GROUPS``; its fields back at their defaults): pass them with ``tier="hard"``."""

def routing_matrix(params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def pretension(params_json: str = "{}") -> _F64: ...
def forward_kinematics(q: _F64, params_json: str = "{}") -> _F64: ...
def jacobian(q: _F64, params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def jacobian_pinv(q: _F64, params_json: str = "{}") -> npt.NDArray[np.float64]: ...
def tendon_forces_9(tau_c: _F64, params_json: str = "{}") -> _F64: ...
def distribute(tau_c: _F64, params_json: str = "{}") -> tuple[_F64, bool]: ...
def joint_law(law: str, tau_d: _F64, tau_dq: _F64, tau: _F64, params_json: str = "{}") -> _F64: ...
def position_17(tau_d: _F64, tau_dq: _F64, params_json: str = "{}") -> _F64: ...
def generic_21(tau_d: _F64, tau_dq: _F64, params_json: str = "{}") -> _F64: ...
def cartesian_law(
    law: str,
    q: _F64,
    f_d: _F64,
    f_dx: _F64,
    f: _F64 | None = None,
    tau: _F64 | None = None,
    q_d: _F64 | None = None,
    params_json: str = "{}",
) -> _F64: ...
def combined_force_28(q: _F64, f_d: _F64, f_dx: _F64, params_json: str = "{}") -> _F64: ...

_F32 = npt.NDArray[np.float32]
_Bools = npt.NDArray[np.bool_]

@final
class PinchSpec:
    """The pinch task's spec (``tendon_task::spec``), built from its configuration without a
    simulation: layouts, the action and its map onto x_d / f_d, clocks, episode length, rewards.

    Args:
        config: ``PinchConfig`` keyword arguments (a ``tier`` key picks the tier they override;
            an unknown or invalid one raises ``ConfigError`` naming it).
        sim_params: tendon-sim ``SimParams`` (nested dict, same rules).
    """

    def __new__(cls, config: dict[str, Any] | None = None, sim_params: dict[str, Any] | None = None) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The full configuration, defaults filled in."""
    def observation_fields(self) -> list[dict[str, Any]]:
        """The observation layout: per field ``name``, ``start``, ``stop``, ``low``, ``high``, ``unit``, ``doc``."""
    def privileged_fields(self) -> list[dict[str, Any]]:
        """The privileged block's layout (``tendon_task::privileged``), fields as in
        ``observation_fields``: the true observation (the observation's fields, noise- and
        latency-free) first, then the object's true state, the contact, the drawn episode, the
        disturbance over the coming step and the target force ahead."""
    @staticmethod
    def info_fields() -> list[tuple[str, str]]:
        """Names and kinds (``"float"``, ``"bool"``, ``"int"``) of the per-step info entries."""
    @staticmethod
    def reward_terms() -> list[dict[str, str]]:
        """The reward terms in the order they are summed: ``name``, ``weight`` (its keyword
        argument), ``info`` (its step-info key), ``doc``."""
    @property
    def ideal_sensing(self) -> bool:
        """Whether every episode's sensing is ideal (no noise, no observation latency): the
        observation is then the true one, bit for bit."""
    @property
    def action_len(self) -> int:
        """Length of an action: 6 (x_d, f_d), or 7 with a stiffness range (then kcp)."""
    @property
    def stiffness_range_n_per_m(self) -> list[float] | None:
        """The range of the Cartesian stiffness kcp (eq. 27) that the seventh action component
        sets, log-uniformly [N/m]; None: no such component."""
    @property
    def nominal_stiffness_n_per_m(self) -> float:
        """The Cartesian stiffness kcp when no action sets it (the sim parameters') [N/m]."""
    @property
    def action_low(self) -> _F64:
        """Lower bounds of the action."""
    @property
    def action_high(self) -> _F64:
        """Upper bounds of the action."""
    @property
    def dt_s(self) -> float:
        """Policy period [s]."""
    @property
    def ticks_per_step(self) -> int:
        """Control ticks per policy step."""
    @property
    def max_episode_steps(self) -> int:
        """Episode length [policy steps] (the registered TimeLimit)."""
    @property
    def tendons(self) -> int:
        """Number of tendons m."""
    @property
    def thumb_pad_top_m(self) -> tuple[float, float, float]:
        """The thumb pad's nominal top centre in the palm frame [m]: the origin of ``object_rel_pad``."""
    @property
    def tip_pad_radius_m(self) -> float:
        """Radius of the fingertip pad, a sphere centred on the endpoint x [m]."""
    def targets_of(self, actions: Any) -> _F64:
        """The Cartesian targets x_d [m], ẋ_d [m/s], f_d [N] (9 values) of an action, or (n, 9)
        of n actions; actions are clipped into their bounds."""
    def stiffness_of(self, actions: Any) -> Any:
        """The Cartesian stiffness kcp of eq. (27) [N/m] an action sets (a float), or n actions
        ((n,)): the seventh component's, or the nominal one without a stiffness range."""
    def action_of(self, x_d: Any, f_d: Any, stiffness_n_per_m: float | None = None) -> _F64:
        """The actions whose targets are x_d [m] and f_d [N] (each (3,) or (n, 3)), clipped into
        the action bounds: (action_len,) or (n, action_len); with a stiffness range the seventh
        component sets stiffness_n_per_m (None: the nominal stiffness) [N/m]."""

@final
class Pinch:
    """One env of the pinch task (``tendon_task::pinch``): config, seeded episode draws,
    observation, reward, success and termination in Rust, one call per step.

    Args:
        config: ``PinchConfig`` keyword arguments (missing keys default; an unknown or invalid
            one raises ``ConfigError`` naming it).
        sim_params: tendon-sim ``SimParams`` (nested dict, same rules).
        render_width, render_height: the frames of ``render`` [pixels] (1…4096).
        privileged: each observation is followed by the privileged block (its layout:
            ``PinchSpec.privileged_fields``), for critics, teachers and oracles.
    """

    def __new__(
        cls,
        config: dict[str, Any] | None = None,
        sim_params: dict[str, Any] | None = None,
        render_width: int = 256,
        render_height: int = 256,
        privileged: bool = False,
    ) -> Self: ...
    def spec(self) -> PinchSpec:
        """The task's spec."""
    @property
    def privileged(self) -> bool:
        """Whether each observation is followed by the privileged block."""
    @property
    def is_seeded(self) -> bool:
        """Whether a seed was ever given to ``reset``."""
    @property
    def steps(self) -> int:
        """Steps since the last reset."""
    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[_F32, dict[str, Any]]:
        """Resets to the next episode of the seed stream (restarted at ``seed`` if given; the
        first reset needs one). ``options`` fix single episode values (``ConfigError`` if invalid).
        Returns the observation and the reset info (``q``, ``tip_position``, ``tip_force``,
        ``target_force_n``, ``scene``, ``conditions``)."""
    def step(self, action: Any) -> tuple[_F32, float, bool, bool, dict[str, Any]]:
        """One policy step: (observation, reward, terminated, truncated, info).

        Raises:
            TypeError: a non-real action dtype.
            ValueError: a wrong shape or NaN/inf entries (the task names them).
            SimulationError: the simulation diverged (reset to continue).
        """
    def bodies(self) -> list[dict[str, Any]]:
        """The scene's bodies, as ``Sim.bodies``."""
    def body_poses(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """The bodies' poses and enabled flags now, as ``Sim.body_poses``."""
    def readouts(self) -> _F64:
        """The simulation's flat readouts (``readout_layout(tendons)``)."""
    def episode(self) -> dict[str, Any]:
        """The current episode (``scene``, ``target_force_n``, ``conditions``)."""
    def render(self) -> npt.NDArray[np.uint8]:
        """An RGB frame (render_height, render_width, 3) of the scene."""
    def snapshot_bytes(self) -> bytes:
        """The whole state as versioned bytes (``pickle`` and ``copy`` use them)."""
    @staticmethod
    def from_snapshot_bytes(data: bytes, render_width: int = 256, render_height: int = 256) -> Pinch:
        """An object from ``snapshot_bytes()``; it continues bit-identically. ``ConfigError``
        for bytes of another format version or another kind of object."""

@final
class Research:
    """A research env (``tendon_task::research``): joint (q_d, τ_d) or Cartesian (x_d, f_d)
    targets under any law of its family; the action map and checks, observation and reward in
    Rust, one call per step.

    Args:
        kind: ``joint`` or ``cartesian``.
        controller: a law of that family (``JOINT_LAWS`` / ``CARTESIAN_LAWS``).
        plant: one of ``PLANTS``.
        action_scale: ``normalized`` (``[-1, 1]`` affine onto the bounds) or ``si``.
        tau_range_nm: joint torque bound [N·m] (1e-6…10; joint kind only).
        sim_params: tendon-sim ``SimParams`` (nested dict).
        render_width, render_height: the frames of ``render`` [pixels] (1…4096).
    """

    def __new__(
        cls,
        kind: str,
        controller: str,
        plant: str,
        action_scale: str,
        tau_range_nm: float,
        sim_params: dict[str, Any] | None = None,
        render_width: int = 256,
        render_height: int = 256,
    ) -> Self: ...
    @property
    def sim(self) -> Sim:
        """The simulation it steps."""
    def observation_fields(self) -> list[dict[str, Any]]:
        """The observation fields in order: name, start, stop, low, high, unit, doc."""
    @property
    def action_low(self) -> _F64:
        """Lower bounds of the action space."""
    @property
    def action_high(self) -> _F64:
        """Upper bounds of the action space."""
    def reset(self) -> tuple[_F32, dict[str, Any]]:
        """Resets to the nominal scene: (observation, info with q, tip_position, tip_force)."""
    def step(self, action: Any) -> tuple[_F32, float, dict[str, Any]]:
        """One policy step: (observation, reward, info with every control tick and the state after).

        Raises:
            TypeError: a non-real action dtype.
            ValueError: a wrong shape or NaN/inf entries.
            SimulationError: the simulation diverged (reset to continue).
        """
    def render(self) -> npt.NDArray[np.uint8]:
        """An RGB frame (height, width, 3) of the rapier scene."""
    @classmethod
    def from_sim(cls, sim: Sim, args: tuple[str, str, float, int, int]) -> Self:
        """A research env stepping ``sim`` (pickle and copy use it)."""
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class PinchVector:
    """N pinch envs stepped by one call on a rayon pool (GIL released), with seeding, the time
    limit and autoreset in Rust; bit-identical to N ``Pinch`` envs on any number of threads.

    Args:
        num_envs: N ≥ 1.
        num_threads: pool size (0: all cores).
        autoreset_mode: ``"next_step"`` or ``"same_step"``.
        max_episode_steps: the time limit (None: the task's ``max_episode_steps``).
        config, sim_params, render_width, render_height, privileged: as for ``Pinch`` (rows of
            ``obs`` and ``final_obs`` are then the observation followed by the privileged block).
    """

    def __new__(
        cls,
        num_envs: int,
        num_threads: int = 0,
        autoreset_mode: str = "next_step",
        max_episode_steps: int | None = None,
        config: dict[str, Any] | None = None,
        sim_params: dict[str, Any] | None = None,
        render_width: int = 256,
        render_height: int = 256,
        privileged: bool = False,
    ) -> Self: ...
    def spec(self) -> PinchSpec:
        """The task's spec (every env shares it)."""
    @property
    def privileged(self) -> bool:
        """Whether each row is the observation followed by the privileged block."""
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int: ...
    @property
    def max_episode_steps(self) -> int: ...
    def reset(self, seeds: list[int | None], options: Any, obs: _F32) -> None:
        """Resets every env in parallel (env i with ``seeds[i]``; None: the next episode of its
        stream; ``options``: None, one mapping for all or a list of N), writing the observations
        into ``obs`` (N × obs_len)."""
    def reset_env(self, i: int, seed: int | None, options: dict[str, Any] | None, obs: _F32) -> None:
        """Resets env i alone, writing its observation into ``obs`` (obs_len)."""
    def step(
        self,
        actions: Any,
        obs: _F32,
        rewards: _F64,
        terminated: _Bools,
        truncated: _Bools,
        infos: _F64,
        stepped: _Bools,
        reset: _Bools,
        final_obs: _F32,
        active: _Bools | None = None,
    ) -> list[tuple[int, Exception]]:
        """Steps every env, or those where ``active`` (N bools) is true (actions N × action_len,
        any real dtype; TypeError for others, ValueError for a wrong shape or non-finite entries
        of an active row), autoresetting as the mode says,
        writing the caller-owned buffers in place; returns (index, SimulationError) of envs
        that diverged."""
    def reset_info(self, i: int) -> dict[str, Any]:
        """Env i's reset info (as ``Pinch.reset`` returns it)."""
    def episode_steps(self, i: int) -> int: ...
    def readouts(self, i: int) -> _F64: ...
    def render(self, i: int, width: int | None = None, height: int | None = None) -> npt.NDArray[np.uint8]:
        """An RGB frame of env i (the render size unless given)."""
    def snapshot_bytes(self) -> bytes:
        """The whole state as versioned bytes (``pickle`` and ``copy`` use them)."""
    @staticmethod
    def from_snapshot_bytes(data: bytes, render_width: int = 256, render_height: int = 256) -> PinchVector:
        """An object from ``snapshot_bytes()``; it continues bit-identically. ``ConfigError``
        for bytes of another format version or another kind of object."""

def scene_builds() -> int:
    """How many rapier worlds this process has built (a diagnostic: importing tendon_env builds none)."""
