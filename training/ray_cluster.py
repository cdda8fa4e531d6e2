"""Joining Ray for the training scripts: one place for ``--ray`` / ``--address`` handling.

``connect(None)`` starts Ray in this process (all CPUs of the machine); ``connect("auto")`` joins
the cluster started on this machine by ``ray start --head``; ``connect("HOST:PORT")`` joins that
cluster's GCS. An address that does not answer fails within seconds with a message saying so,
instead of Ray's retry loop. Ray ≥ 2.61 clusters use token authentication: the driver needs the
cluster's token (``RAY_AUTH_TOKEN`` or ``~/.ray/auth_token``, see ``ray get-auth-token``).
"""

from __future__ import annotations

import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

CONNECT_TIMEOUT_S = 5.0


class RayConnectError(SystemExit):
    """The Ray cluster could not be reached (a SystemExit: the scripts print it and exit 1)."""


def _check_reachable(address: str) -> None:
    """Fails within seconds unless a Ray GCS answers at ``address``: the TCP connection must open
    (``CONNECT_TIMEOUT_S``) and Ray's own GCS client must get the cluster id (what ``ray
    health-check`` does; it fails at once on a server that is not a GCS). ``ray.init`` alone would
    retry for about 20 s, and a network that accepts every connection (a proxy, a sandbox)
    passes a plain TCP check."""
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise RayConnectError(
            f"--address {address!r}: expected 'auto' or HOST:PORT of a Ray head node (the GCS port, 6379 by default)"
        )
    hint = "start one with `ray start --head` or give the address `ray start --head` printed"
    try:
        with socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as e:
        raise RayConnectError(f"--address {address}: no Ray head node answers there ({e}); {hint}") from None
    from ray._raylet import GcsClient
    from ray.exceptions import AuthenticationError

    try:
        GcsClient(address=address)
    except AuthenticationError:
        raise
    except Exception as e:  # RpcError and kin: something answers, but not a Ray GCS
        raise RayConnectError(
            f"--address {address}: no Ray head node answers there ({type(e).__name__}: {e}); {hint}"
        ) from None


def connect(address: str | None, **init_kwargs: Any) -> Any:
    """Initialises Ray (see the module docstring) and returns ``ray``. Workers inherit this
    process's ``PYTHONPATH`` only on this machine; on a cluster every node needs
    ``pip install "tendon_env[ray]"``."""
    import ray

    if ray.is_initialized():
        return ray
    if address is not None and address != "auto" and not address.startswith("ray://"):
        _check_reachable(address.removeprefix("ray://"))
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False} | init_kwargs
    try:
        if address is None:
            ray.init(
                address="local", num_cpus=kwargs.pop("num_cpus", os.cpu_count()), **kwargs
            )  # a new instance, never a running one
        else:
            kwargs.pop("num_cpus", None)
            kwargs.pop("include_dashboard", None)
            ray.init(address=address, **kwargs)
    except ConnectionError as e:
        raise RayConnectError(f"--address {address}: {e}") from None
    return ray


@dataclass
class LocalCluster:
    """A Ray cluster of ``ray start`` nodes on 127.0.0.1 (see :func:`local_cluster`)."""

    address: str
    env: dict[str, str]  # the environment a driver needs to join it (its auth token)
    nodes: list[subprocess.Popen]

    def processes(self) -> list[Any]:
        """Every process of the cluster's nodes (psutil.Process), workers included."""
        import psutil

        procs = []
        for node in self.nodes:
            try:
                procs.extend(psutil.Process(node.pid).children(recursive=True))
            except psutil.Error:
                pass
        return procs


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_nodes(env: dict[str, str], address: str, n: int, timeout_s: float) -> None:
    probe = (
        f"import ray; ray.init(address={address!r}, log_to_driver=False); print(sum(x['Alive'] for x in ray.nodes()))"
    )
    deadline, last = time.time() + timeout_s, ""
    while time.time() < deadline:
        r = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=60)
        if r.returncode == 0 and r.stdout.strip().splitlines()[-1:] == [str(n)]:
            return
        last = r.stderr[-2000:]
        time.sleep(1)
    raise RuntimeError(f"the Ray cluster at {address} did not reach {n} nodes in {timeout_s:.0f} s: {last}")


@contextmanager
def local_cluster(
    nodes: int = 2, cpus_per_node: int = 1, log_dir: Path | None = None, timeout_s: float = 90
) -> Iterator[LocalCluster]:
    """``ray start --head`` and ``nodes - 1`` ``ray start --address`` worker nodes on 127.0.0.1,
    ``cpus_per_node`` CPUs each, a fresh auth token, usage stats off; every node is stopped on
    exit, also on an error (``ray start --block`` stops its node's processes on SIGTERM; a node
    that does not stop in 30 s is killed with its process group). For tests and benchmarks
    on one machine."""
    port = _free_port()
    address = f"127.0.0.1:{port}"
    env = os.environ | {"RAY_AUTH_TOKEN": secrets.token_hex(32), "RAY_USAGE_STATS_ENABLED": "0"}
    ray_bin = str(Path(sys.executable).with_name("ray"))
    common = ["--block", "--num-cpus", str(cpus_per_node), "--node-ip-address", "127.0.0.1", "--disable-usage-stats"]
    procs: list[subprocess.Popen] = []

    def start(name: str, args: list[str]) -> None:
        cmd = [ray_bin, "start", *args, *common]
        if log_dir is None:
            procs.append(
                subprocess.Popen(
                    cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, start_new_session=True
                )
            )
            return
        with open(log_dir / f"{name}.log", "w") as log:  # the child keeps its own descriptor
            procs.append(subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True))

    try:
        start("head", ["--head", "--port", str(port), "--include-dashboard", "false"])
        _wait_nodes(env, address, 1, timeout_s)
        for k in range(1, nodes):
            start(f"worker{k}", ["--address", address])
        _wait_nodes(env, address, nodes, timeout_s)
        yield LocalCluster(address, env, procs)
    finally:
        for node in reversed(procs):
            node.send_signal(signal.SIGTERM)
        for node in reversed(procs):
            try:
                node.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(node.pid, signal.SIGKILL)
                node.wait()
