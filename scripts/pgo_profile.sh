#!/usr/bin/env bash
# Regenerates pgo/<level>.profdata, the profile of the profile-guided extension builds for this
# machine's CPU level (scripts/cpu_target.sh; TENDON_ENV_CPU=x86-64-v3 for a lower one)
# (pgo/README.md): builds the extension instrumented (-Cprofile-generate) exactly as
# scripts/build_wheel.sh builds it (same crates, features and CPU level, so that the symbols match),
# installs it into a scratch folder, runs pgo/workload.py on it (what training and the benchmarks
# run) and merges the counts. Rerun it after changing the hot path (the task's step, the
# controller, the sim, rapier) or the Rust toolchain: a stale profile costs speed, never
# correctness.
#
#   bash scripts/pgo_profile.sh [PYTHON [LLVM_PROFDATA]]   (PYTHON: an interpreter with the
#                                                          package's dependencies: .venv's)
#
# LLVM_PROFDATA: an llvm-profdata that reads this rustc's raw profiles (format 10: LLVM >= 19;
# Debian's `apt-get install llvm-19`, or rustup's llvm-tools); found on its own when not given.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${1:-.venv/bin/python}"
profdata="${2:-}"
if [ -z "$profdata" ]; then
    for p in "$(rustc --print sysroot)"/lib/rustlib/*/bin/llvm-profdata \
        $(ls -d /usr/lib/llvm-*/bin/llvm-profdata 2>/dev/null | sort -t- -k2 -n -r); do
        if [ -x "$p" ]; then profdata="$p"; break; fi
    done
fi
[ -n "$profdata" ] || {
    echo "$0: no llvm-profdata found: apt-get install llvm-19 (or rustup component add llvm-tools), or pass its path" >&2
    exit 2
}
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
unset RUSTFLAGS
. scripts/cpu_target.sh   # the CPU level the wheel is built for (the profile is for it alone)
TENDON_ENV_PGO=0 . scripts/pgo.sh   # pgo_fingerprint only: this build is instrumented, not guided
made_for="$(pgo_fingerprint)"
echo "==> building the extension instrumented (about 3 min on 2 cores)"
RUSTFLAGS="${RUSTFLAGS:+$RUSTFLAGS }-Cprofile-generate=$work/raw" CARGO_TARGET_DIR="$work/target" \
    "$PY" -m maturin build --release --locked --out "$work/dist"
rm -rf "$work/raw"   # the build scripts' own profiles
"$PY" -m pip install --quiet --no-deps --target "$work/site" "$work"/dist/tendon_env-*.whl
echo "==> the workload (pgo/workload.py)"
PYTHONPATH="$work/site" "$PY" pgo/workload.py
out="pgo/$TENDON_ENV_CPU_LEVEL"
"$profdata" merge --sparse -o "$out.profdata" "$work"/raw/*.profraw
echo "$made_for" > "$out.made-for"
echo "==> $out.profdata ($(du -h "$out.profdata" | cut -f1)), for $made_for"
