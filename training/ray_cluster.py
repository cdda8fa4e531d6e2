"""Joining Ray for the training scripts: one place for ``--ray`` / ``--address`` handling.

``connect(None)`` starts Ray in this process (all CPUs of the machine); ``connect("auto")`` joins
the cluster started on this machine by ``ray start --head``; ``connect("HOST:PORT")`` joins that
cluster's GCS. An address that does not answer fails within seconds with a message saying so,
instead of Ray's retry loop. Ray ≥ 2.61 clusters use token authentication: the driver needs the
cluster's token (``RAY_AUTH_TOKEN`` or ``~/.ray/auth_token``, see ``ray get-auth-token``).
"""

from __future__ import annotations

import os
import socket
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
        raise RayConnectError(f"--address {address!r}: expected 'auto' or HOST:PORT of a Ray head node (the GCS port, 6379 by default)")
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
        raise RayConnectError(f"--address {address}: no Ray head node answers there ({type(e).__name__}: {e}); {hint}") from None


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
            ray.init(address="local", num_cpus=kwargs.pop("num_cpus", os.cpu_count()), **kwargs)  # a new instance, never a running one
        else:
            kwargs.pop("num_cpus", None)
            kwargs.pop("include_dashboard", None)
            ray.init(address=address, **kwargs)
    except ConnectionError as e:
        raise RayConnectError(f"--address {address}: {e}") from None
    return ray
