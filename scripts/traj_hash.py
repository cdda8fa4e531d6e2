"""A fingerprint of the dynamics as Python sees them: hashes every observation, reward, flag and
info value of Pinch-v1 episodes — random actions, the scripted grasp, and the native vector env
on 1 and 2 threads. An optimisation that claims to keep trajectories bit-identical must leave
every printed hash unchanged (compare against the output of the unmodified build).

    python scripts/traj_hash.py [--episodes 20] [--steps 250] [--exclude KEY ...] [--rename NEW=OLD ...]

``--exclude KEY`` leaves a dict key (and its ``_KEY`` mask) out of the hash, ``--rename NEW=OLD``
hashes key NEW under its old name OLD (nested keys too): with them, a change that only adds or
renames info keys can be compared with the hashes printed before it.
"""

from __future__ import annotations

import argparse
import hashlib
from typing import Any

import gymnasium as gym
import numpy as np

import tendon_env
from tendon_env.scripted import ScriptedPinch

EXCLUDE: set[str] = set()
RENAME: dict[str, str] = {}


def _renamed(key: str) -> str:
    """A key under its old name (a Gymnasium mask ``_key`` too)."""
    if key.startswith("_") and key[1:] in RENAME:
        return "_" + RENAME[key[1:]]
    return RENAME.get(key, key)


def feed(h: Any, x: Any) -> None:
    if isinstance(x, dict):
        x = {_renamed(k): v for k, v in x.items() if k not in EXCLUDE and k.lstrip("_") not in EXCLUDE}
        for k in sorted(x):
            h.update(k.encode())
            feed(h, x[k])
    elif isinstance(x, (list, tuple)):
        for v in x:
            feed(h, v)
    elif isinstance(x, (str, bytes)):
        h.update(x.encode() if isinstance(x, str) else x)
    elif x is None:
        h.update(b"None")
    else:
        a = np.asarray(x)
        if a.dtype == object:  # element by element (the raw bytes would be pointers)
            h.update(str(a.shape).encode())
            for v in a.ravel():
                feed(h, v)
            return
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())


def single(episodes: int, steps: int, scripted: bool) -> tuple[str, int]:
    env = gym.make("tendon_env/Pinch-v1")
    h = hashlib.sha256()
    rng = np.random.default_rng(7)
    policy = ScriptedPinch(env) if scripted else None
    contact = 0
    for ep in range(episodes):
        obs, info = env.reset(seed=1000 + ep)
        feed(h, (obs, info))
        state = None
        for _ in range(steps):
            if policy is not None:
                a, state = policy.predict(obs, state)
            else:
                a = rng.uniform(-1, 1, 6).astype(np.float32)
            obs, r, term, trunc, info = env.step(a)
            feed(h, (obs, float(r), bool(term), bool(trunc), info))
            contact += int(info.get("in_contact", False))
            if term or trunc:
                break
    return h.hexdigest()[:16], contact


def vector(threads: int, n: int, steps: int) -> str:
    env = tendon_env.make_vec(num_envs=n, num_threads=threads)
    h = hashlib.sha256()
    obs, info = env.reset(seed=0)
    feed(h, (obs, info))
    rng = np.random.default_rng(3)
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, (n, 6)).astype(np.float32))
        feed(h, (obs, r, term, trunc, info))
    return h.hexdigest()[:16]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--steps", type=int, default=250)
    p.add_argument("--exclude", action="append", default=[], help="a dict key to leave out of the hash")
    p.add_argument("--rename", action="append", default=[], help="NEW=OLD: hash key NEW as OLD")
    a = p.parse_args()
    EXCLUDE.update(a.exclude)
    RENAME.update(dict(r.split("=", 1) for r in a.rename))
    rand, c1 = single(a.episodes, a.steps, False)
    print(f"random   {a.episodes}x{a.steps}: {rand} (contact steps {c1})")
    scr, c2 = single(5, a.steps, True)
    print(f"scripted 5x{a.steps}: {scr} (contact steps {c2})")
    v1, v2 = vector(1, 8, 300), vector(2, 8, 300)
    print(f"vector 8 envs x 300 steps, 1 thread: {v1}, 2 threads: {v2}")


if __name__ == "__main__":
    main()
