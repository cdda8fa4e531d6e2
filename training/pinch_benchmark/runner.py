"""Fixed episode lists on the native vector env: what an episode drew and its per-step traces."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

import tendon_env
from tendon_env.observation import observation_part

if TYPE_CHECKING:
    from .policies import Policy


@dataclass
class Episode:
    """One episode: where it ran, what it drew, how it went (traces per policy step, each read
    from the task's step info: nothing here re-derives a rule of the task)."""

    tier: str
    seed: int
    conditions: dict[str, float | str] = field(default_factory=dict)
    success: bool = False
    fell: bool = False
    force: list[float] = field(default_factory=list)
    target: list[float] = field(default_factory=list)
    tip_z: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)  # the task's `in_band`
    since_withdraw_s: list[float] = field(default_factory=list)  # the task's `time_since_withdraw_s`
    dt_s: float = 0.0  # the task's policy step [s]
    peak_tendon_force_n: float = 0.0
    range_ticks: int = 0
    scaled_ticks: int = 0
    ticks: int = 0
    slip_m: float = 0.0


#: tier → policy name → its episodes, by seed.
Results = dict[str, dict[str, list[Episode]]]


def drawn_conditions(info: dict[str, Any]) -> dict[str, float | str]:
    """The conditions an episode drew (from its reset info), flat, for plots and the CSV."""
    ep, c = info["scene"], info["conditions"]
    o, plant = ep["object"], ep["plant"]
    radii = np.asarray(plant["routing_radii_scale"], float)
    return {
        "shape": o["shape"],
        "size_mm": 1e3 * o["size_m"],
        "mass_g": 1e3 * o["mass_kg"],
        "friction": o["friction"],
        "yaw_rad": o["yaw_rad"],
        "target_n": float(info["target_force_n"]),
        "force_changes": len(c["force_profile"]),
        "impulse_ns": c["impulse_ns"] if c["impulses"] else 0.0,
        "pull_n": c["pull_n"] if c["pulls"] else 0.0,
        "noise_scale": c["noise_scale"],
        "latency_steps": c["obs_latency_steps"] + c["action_latency_steps"],
        "pad_friction": ep["pad"]["friction"],
        "plant_radii_error": float(np.max(np.abs(radii - 1.0))),
        "plant_stiffness_scale": plant["tendon_stiffness_scale"],
        "plant_pretension_scale": plant["pretension_scale"],
    }


class NoProgress:
    """A progress bar that shows nothing (a Ray task's)."""

    def update(self, n: int) -> None:
        pass


class Batch:
    """The policy's input rows of either observation mode (a Box's array, or a dict of arrays)."""

    def __init__(self, space: Any, batch: int) -> None:
        shapes = {k: s.shape for k, s in space.items()} if hasattr(space, "spaces") else {"": space.shape}
        self.rows = {k: np.zeros((batch, *shape), np.float32) for k, shape in shapes.items()}

    def obs(self) -> Any:
        return self.rows[""] if "" in self.rows else self.rows

    def set(self, where: Any, value: Any) -> None:
        for k, rows in self.rows.items():
            rows[where] = value if k == "" else value[k]


def run_policy(
    policy: Policy,
    seeds: list[int],
    n_envs: int,
    progress: Any,
    tier: str = "default",
    num_threads: int = 0,
    overrides: dict[str, Any] | None = None,
) -> list[Episode]:
    """Runs every seed once on a native vector env of the tier (made with the policy's action
    options, ``policy.env_kwargs``, and ``overrides`` of its fields; ``num_threads`` rayon
    threads, 0 = all cores) in the policy's observation mode; returns per-episode traces. The
    policy always acts on a batch of ``n_envs`` rows (padded when fewer seeds than envs): a
    network's floating-point sums depend on the batch size, so a shard of a Ray run gives the
    same episodes as the local run."""
    batch = n_envs
    n_envs = max(1, min(n_envs, len(seeds)))  # every env slot runs an episode
    env = tendon_env.make_vec(
        num_envs=n_envs,
        autoreset_mode="same_step",
        num_threads=num_threads,
        observation_mode=policy.observation_mode,
        tier=tier,
        **{**policy.env_kwargs, **(overrides or {})},
    )
    dt_s = float(env.task_spec.dt_s)
    todo = list(seeds)
    episodes: list[Episode] = []
    current: list[Episode | None] = [None] * n_envs
    rows = Batch(env.single_observation_space, batch)
    tip_z = env.observation_layout["tip_position"].start + 2
    running = np.zeros(batch, np.int64)

    def start(i: int) -> None:
        seed = todo.pop(0)
        first, info = env.reset_env(i, seed)  # the episode of `seed`
        rows.set(i, first)
        current[i] = Episode(tier, seed, drawn_conditions(info), dt_s=dt_s)
        running[i] = seed

    active = np.zeros(batch, bool)
    for i in range(n_envs):
        if todo:
            start(i)
            active[i] = True
    state, starts = None, active.copy()
    while active.any():
        action, state = policy.act(rows.obs(), state, starts, running)
        # Idle slots are not simulated, nor their action rows read.
        new, _, term, trunc, info = env.step(np.asarray(action, np.float32)[:n_envs], active[:n_envs])
        rows.set(slice(0, n_envs), new)
        obs = observation_part(rows.obs())
        starts = np.zeros(batch, bool)
        done = term | trunc
        for i in np.flatnonzero(active):
            ep = current[i]
            src = info["final_info"] if done[i] else info
            ep.force.append(float(src["grip_force_n"][i]))
            ep.target.append(float(src["target_force_n"][i]))
            ep.tip_z.append(float((observation_part(info["final_obs"][i]) if done[i] else obs[i])[tip_z]))
            ep.ok.append(bool(src["in_band"][i]))
            ep.since_withdraw_s.append(float(src["time_since_withdraw_s"][i]))
            ep.peak_tendon_force_n = max(ep.peak_tendon_force_n, float(src["peak_tendon_force_n"][i]))
            ep.range_ticks += int(src["tendon_range_ticks"][i])
            ep.scaled_ticks += int(src["torque_scaled_ticks"][i])
            ep.ticks += int(src["ticks"][i])
            if done[i]:
                ep.success, ep.fell, ep.slip_m = (
                    bool(src["is_success"][i]),
                    bool(src["object_fell"][i]),
                    float(src["slip_m"][i]),
                )
                episodes.append(ep)
                progress.update(1)
                if todo:
                    start(i)
                    starts[i] = True
                else:
                    active[i] = False
    return sorted(episodes, key=lambda e: e.seed)
