"""Regenerates the README's generated sections from the code (the benchmark tier table, from the
Rust tiers). ``tests/test_tiers.py`` fails when the README is out of date.

    python scripts/update_readme.py
"""

from __future__ import annotations

import re
from pathlib import Path

from tendon_env.envs.pinch import tier_table

README = Path(__file__).resolve().parents[1] / "README.md"


def main() -> None:
    text = README.read_text()
    new, n = re.subn(
        r"(<!-- tiers:begin -->\n)(?:.*?\n)?(<!-- tiers:end -->)",
        lambda m: m.group(1) + tier_table() + "\n" + m.group(2),
        text,
        flags=re.S,
    )
    if n != 1:
        raise SystemExit("README.md: expected one <!-- tiers:begin --> ... <!-- tiers:end --> section")
    README.write_text(new)


if __name__ == "__main__":
    main()
