"""Record one Pinch episode of a policy for rerun's 3-D timeline viewer, or serve it.

    python training/view.py --policy scripted --tier hard --seed 900003 --out episode.rrd
    rerun episode.rrd                      # open it (rerun-sdk, in the viewer extra)
    python training/view.py --policy training/policies/ppo_residual_pinch --tier hard --seed 900003 --serve

``--policy`` takes what ``training/benchmark.py --policy`` takes (``scripted``, ``random``,
``oracle``, a training output, an RLlib export); ``--stiffness-range LO HI`` puts it on the stiffness
action as the benchmark's flag does (``scripted@600`` holds 600 N/m; a policy trained on the action
takes its config's range without the flag). ``--serve`` writes the recording, then serves
rerun's web viewer on 127.0.0.1 (``--web-port``, gRPC on ``--grpc-port``) until interrupted; the
URL to open is printed. Needs the viewer extra: ``pip install "tendon_env[viewer]"``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from pinch_benchmark.cli import BENCHMARK_SEED, action_kwargs, add_stiffness_range  # noqa: E402
from pinch_benchmark.policies import Policy  # noqa: E402
from pinch_benchmark.recordings import record_episode  # noqa: E402
from tendon_env.envs.pinch import TIERS  # noqa: E402


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", required=True, help="as training/benchmark.py --policy")
    p.add_argument("--tier", default="default", choices=list(TIERS))
    p.add_argument(
        "--seed",
        type=int,
        default=BENCHMARK_SEED,
        help=f"the episode's seed (default {BENCHMARK_SEED}, the benchmark's first)",
    )
    add_stiffness_range(p)
    p.add_argument("--out", type=Path, default=Path("episode.rrd"), help="the recording (default episode.rrd)")
    p.add_argument("--serve", action="store_true", help="serve rerun's web viewer on 127.0.0.1 after recording")
    p.add_argument("--web-port", type=int, default=9090, help="the web viewer's HTTP port (default 9090)")
    p.add_argument("--grpc-port", type=int, default=9876, help="the gRPC port the viewer reads from (default 9876)")
    return p


def serve_command(path: Path, web_port: int, grpc_port: int) -> list[str]:
    """rerun's CLI serving the web viewer with ``path`` loaded, on loopback only."""
    return [
        sys.executable,
        "-m",
        "rerun",
        "--serve-web",
        "--bind",
        "127.0.0.1",
        "--web-viewer-port",
        str(web_port),
        "--port",
        str(grpc_port),
        str(path),
    ]


def viewer_url(web_port: int, grpc_port: int) -> str:
    return f"http://127.0.0.1:{web_port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc_port}%2Fproxy"


def main(argv: list[str] | None = None) -> None:
    p = parser()
    a = p.parse_args(argv)
    policy = Policy(a.policy, env_kwargs=action_kwargs(p, a) or None)
    r = record_episode(policy, a.tier, a.seed, a.out)
    outcome = "success" if r.success else "failure"
    print(f"{a.out}: {policy.name} on {a.tier}, seed {a.seed}: {outcome}, {len(r.force)} steps")
    if not a.serve:
        print(f"open it with: rerun {a.out}")
        return
    print(f"serving the web viewer: {viewer_url(a.web_port, a.grpc_port)} (Ctrl-C stops)", flush=True)
    try:
        subprocess.run(serve_command(a.out, a.web_port, a.grpc_port), check=True)
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
