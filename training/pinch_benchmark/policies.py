"""The policies the benchmark compares, loaded from their spec and acting on raw observations."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tendon_env.observation import true_observation
from tendon_env.scripted import ScriptedPinch, spec_of_env_kwargs

#: The privileged policies' prefix: ``privileged:SPEC`` is policy SPEC fed the true observation.
PRIVILEGED = "privileged:"
#: What makes a directory an ensemble: its members' directories, relative to it (``members:``).
ENSEMBLE_FILE = "ensemble.yaml"
#: The env options that change what a policy emits (its action map): a policy carries them, and
#: every env it runs on is made with them.
ACTION_OPTIONS = ("stiffness_range_n_per_m",)
#: The hand-written grasps, which take a fixed stiffness as ``NAME@K`` (K in N/m).
HAND_WRITTEN = ("scripted", "oracle")


def action_options(env_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """The options of ``env_kwargs`` that shape the action (``ACTION_OPTIONS``), normalised
    (a range as a list of floats) so that a config's and a command line's compare equal."""
    kw = env_kwargs or {}
    return {k: [float(v) for v in kw[k]] for k in ACTION_OPTIONS if kw.get(k) is not None}


def hand_written(spec: str) -> bool:
    """Whether ``spec`` names a hand-written grasp (``scripted``, ``oracle``, maybe ``@K``)."""
    return spec.partition("@")[0] in HAND_WRITTEN


def fixed_stiffness(spec: str, env_kwargs: dict[str, Any]) -> tuple[str, float | None]:
    """A hand-written grasp's spec split into its name and the stiffness kcp [N/m] of ``NAME@K``
    (None: the nominal one); a K needs the env's stiffness action."""
    base, at, k = spec.partition("@")
    if not at:
        return base, None
    try:
        kcp = float(k)
    except ValueError:
        raise SystemExit(f"--policy {spec}: the stiffness after '@' must be a number [N/m], got {k!r}") from None
    if "stiffness_range_n_per_m" not in env_kwargs:
        raise SystemExit(f"--policy {spec}: a fixed stiffness needs the env's stiffness action (--stiffness-range)")
    lo, hi = env_kwargs["stiffness_range_n_per_m"]
    if not lo <= kcp <= hi:
        raise SystemExit(f"--policy {spec}: {kcp:g} N/m is outside the stiffness range [{lo:g}, {hi:g}] N/m")
    return base, kcp


class Policy:
    """A named policy acting on raw Pinch-v1 observations of N envs.

    ``spec`` is ``scripted``, ``random``, ``oracle`` (:class:`tendon_env.oracle.PrivilegedPinch`),
    ``privileged:SPEC`` (policy SPEC fed the privileged block's true observation instead of its
    sensed one: a teacher, not deployable), an SB3 training output (one trained with ``policy:
    privileged`` reads the privileged block too: a teacher as well, named ``oracle:…``) (``train.py --out`` or its
    ``best/``) or an RLlib export (``train_rllib.py``'s ``best/`` or ``policy/``). The name in the
    report comes from ``spec`` (privileged policies' names start with ``oracle:``); the files are
    read from ``root`` (default ``spec``: a Ray task passes the copy it unpacked).
    ``observation_mode`` is the env's mode the policy needs.

    ``env_kwargs``: the options of the env it acts on; those that shape the action
    (``ACTION_OPTIONS``: the stiffness action) are kept in ``self.env_kwargs``, and every env the
    benchmark runs it on is made with them. None: a trained policy's are its config's, the others'
    none (Pinch-v1's six components); given, a trained policy's config must have the same. On an
    env with the stiffness action, ``scripted@K`` and ``oracle@K`` hold kcp = K N/m (without
    ``@K``: the nominal, the paper's 1333 N/m)."""

    def __init__(self, spec: str, root: Path | None = None, env_kwargs: dict[str, Any] | None = None) -> None:
        self.spec = spec
        self._given = None if env_kwargs is None else action_options(env_kwargs)
        self.env_kwargs: dict[str, Any] = self._given or {}
        self.observation_mode = "flat"
        self._scripted, self._model, self._norm, self._random = None, None, None, False
        self._residual: Any = None  # tendon_env.residual.Residual of a residual policy
        self._asymmetric = False  # an asymmetric actor–critic: fed zeros for its critic's block
        self.privileged_network = False  # trained with policy: privileged: its actor reads the block
        self._inner: Policy | None = None  # the policy a privileged one feeds the true observation
        self._members: list[Policy] = []  # an ensemble's members (their network actions averaged)
        self._config: dict[str, Any] = {}  # an SB3 training output's config.yaml
        if hand_written(spec):
            self._hand_written(spec)
            return
        if spec.startswith(PRIVILEGED):
            self._inner = Policy(spec[len(PRIVILEGED) :], root, env_kwargs)
            self.env_kwargs = self._inner.env_kwargs
            self.name, self.observation_mode = f"oracle:{self._inner.name} (true observation)", "dict"
            return
        if spec == "random":
            self.name, self._random = "random", True
            self._action_len = int(spec_of_env_kwargs(self.env_kwargs).action_len)  # the task's, no world built
            return
        run = Path(spec)
        root = run if root is None else root
        name = run.resolve().parent.name if run.name in ("best", "policy") else run.name
        from tendon_env import rllib

        if rllib.is_exported(root):
            self._model, self.name = rllib.RLlibPolicy(root), f"rllib:{name}"
            return
        if (root / ENSEMBLE_FILE).is_file():
            self._load_ensemble(spec, root, name)
            return
        self._load_sb3(spec, root, name)

    def _hand_written(self, spec: str) -> None:
        """The scripted grasp or the oracle, at the nominal stiffness or at ``@K``."""
        base, kcp = fixed_stiffness(spec, self.env_kwargs)
        task = spec_of_env_kwargs(self.env_kwargs)
        held = "" if kcp is None else f" ({kcp:g} N/m)"
        if base == "oracle":
            from tendon_env.oracle import PrivilegedPinch

            self._scripted, self.observation_mode = PrivilegedPinch(task, stiffness_n_per_m=kcp), "dict"
            self.name = f"oracle:PrivilegedPinch{held}"
        else:
            self.name, self._scripted = f"scripted{held}", ScriptedPinch(task, stiffness_n_per_m=kcp)

    def _own_action(self, spec: str, env_kwargs: dict[str, Any] | None) -> None:
        """Takes the action options a trained policy was trained with; refuses another env's."""
        own = action_options(env_kwargs)
        if self._given is not None and own != self._given:
            trained = own or "none (six components)"
            raise SystemExit(
                f"--policy {spec}: trained with the action options {trained}, the benchmark runs "
                f"{self._given or 'none'} (--stiffness-range must match its config's stiffness_range_n_per_m)"
            )
        self.env_kwargs = own

    def _load_ensemble(self, spec: str, root: Path, name: str) -> None:
        """An ensemble (``train.py`` with ``ensemble_seeds``): members with one residual rule."""
        import yaml

        members = yaml.safe_load((root / ENSEMBLE_FILE).read_text()).get("members")
        if not members or not all(isinstance(m, str) for m in members):
            raise SystemExit(f"--policy {spec}: {ENSEMBLE_FILE} must list its members' directories, got {members!r}")
        self._members = [Policy(str(Path(spec) / m), root / m, self._given) for m in members]
        first = self._members[0]
        if not all(m._model is not None and m._residual is not None and m.learned for m in self._members):
            raise SystemExit(f"--policy {spec}: an ensemble's members must be deployable SB3 residual policies")
        rules = [m._config["residual"] for m in self._members]
        if any(r != rules[0] for r in rules):
            raise SystemExit(f"--policy {spec}: the members' residual configs differ: {rules}")
        if any(m.env_kwargs != first.env_kwargs for m in self._members):
            raise SystemExit(f"--policy {spec}: the members were trained on different actions")
        self._residual, self.observation_mode = first._residual, first.observation_mode
        self.env_kwargs = first.env_kwargs
        self.name = f"{first._config.get('algo', 'ppo')}+scripted:{name}"

    def _load_sb3(self, spec: str, root: Path, name: str) -> None:
        """An SB3 training output: the model, its VecNormalize statistics and its config."""
        import pickle

        import yaml
        from stable_baselines3 import PPO, SAC

        missing = [f for f in ("model.zip", "vecnormalize.pkl", "config.yaml") if not (root / f).is_file()]
        if missing:
            raise SystemExit(
                f"--policy {spec}: not a training output directory (missing {', '.join(missing)}); "
                "give 'scripted', 'random', "
                "a train.py --out (or its best/) or a train_rllib.py export (its best/ or policy/)"
            )
        self._config = cfg = yaml.safe_load((root / "config.yaml").read_text())
        self._own_action(spec, cfg.get("env_kwargs"))
        algo = cfg.get("algo", "ppo")
        self._model = (SAC if algo == "sac" else PPO).load(root / "model.zip", device="cpu")
        with open(root / "vecnormalize.pkl", "rb") as f:
            self._norm = pickle.load(f)
        self._asymmetric = cfg.get("policy") == "asymmetric"
        self.privileged_network = cfg.get("policy") == "privileged"
        if self.privileged_network:  # actor and critic read the privileged block: not deployable
            self.observation_mode = "dict"
        if cfg.get("residual") is not None:  # a correction on top of the scripted grasp
            from tendon_env.residual import Residual, residual_kwargs

            # The action map of the env it was trained on (a stiffness action adds a component).
            spec = spec_of_env_kwargs(cfg.get("env_kwargs"))
            self._residual = Residual(spec, **residual_kwargs(cfg["residual"], deploy=True))
            algo = f"{algo}+scripted"
        self.name = f"oracle:{algo}:{name}" if self.privileged_network else f"{algo}:{name}"

    @property
    def learned(self) -> bool:
        """Whether this is a trained network (not the scripted, random or a privileged policy)."""
        trained = self._model is not None or bool(self._members)
        return trained and self._inner is None and not self.privileged_network

    def act(self, obs: Any, state: Any, starts: np.ndarray, seeds: np.ndarray) -> tuple[np.ndarray, Any]:
        """Actions for N envs; ``starts`` marks envs whose episode (of seed ``seeds[i]``) began."""
        if self._inner is not None:  # the true observation: the privileged block's first part
            return self._inner.act(true_observation(obs), state, starts, seeds)
        if self._scripted is not None:
            return self._scripted.predict(obs, state, starts)
        if self._random:
            # One generator per env, reseeded from the episode's seed: the actions of an episode
            # do not depend on which env slot or shard runs it.
            rngs = state if state is not None else [np.random.default_rng(0) for _ in range(len(obs))]
            for i in np.flatnonzero(starts):
                rngs[i] = np.random.default_rng(int(seeds[i]))
            n = self._action_len
            return np.stack([r.uniform(-1.0, 1.0, n) for r in rngs]).astype(np.float32), rngs
        if self._residual is not None:
            aug, state = self._residual.observe(obs, state, starts)
            return self._residual.act(self._predict(aug), state), state
        return self._predict(obs), None

    def _predict(self, obs: np.ndarray) -> np.ndarray:
        """The network's deterministic action on (normalised) observations; an ensemble's is
        the mean of its members'."""
        if self._members:
            return np.mean([m._predict(obs) for m in self._members], axis=0)
        if self._asymmetric:
            from tendon_env.asymmetric import actor_input

            obs = actor_input(obs, self._model.observation_space)
        action, _ = self._model.predict(
            obs if self._norm is None else self._norm.normalize_obs(obs), deterministic=True
        )
        return action
