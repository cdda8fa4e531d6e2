# Sourced by build_wheel.sh and test_all.sh: the CPU the Rust code is compiled for.
# Where the building machine has x86-64-v3 (AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE: Intel
# Haswell / AMD Zen and later), it builds for it: the same trajectories bit for bit (no fast-math,
# so no fused or reordered float operations) and faster physics (README, "Benchmarks"). The tests
# run the code that ships: test_all.sh compiles with the same flags (one cargo cache for both).
# A wheel for other machines: TENDON_ENV_PORTABLE=1 (baseline x86-64). RUSTFLAGS set by the
# caller, even empty, win. The package refuses to load a v3 build on an older CPU with an
# ImportError that says so (python/tendon_env/_cpu.py), instead of dying of SIGILL.
if [ -z "${RUSTFLAGS+set}" ] && [ -z "${TENDON_ENV_PORTABLE:-}" ] \
    && [ "$(uname -m)" = x86_64 ] && [ -r /proc/cpuinfo ]; then
    cpu_flags=" $(grep -m1 '^flags' /proc/cpuinfo | cut -d: -f2) "
    cpu_v3=1
    # v2 (cx16 popcnt pni=SSE3 ssse3 sse4_1 sse4_2) and v3 (abm = LZCNT in /proc/cpuinfo)
    for f in cx16 popcnt pni ssse3 sse4_1 sse4_2 avx avx2 bmi1 bmi2 f16c fma abm movbe xsave; do
        case "$cpu_flags" in *" $f "*) ;; *) cpu_v3=0 ;; esac
    done
    if [ "$cpu_v3" = 1 ]; then
        export RUSTFLAGS="-C target-cpu=x86-64-v3"
        echo "==> compiling for x86-64-v3 (this CPU has it; TENDON_ENV_PORTABLE=1 for a portable build)"
    fi
    unset cpu_flags cpu_v3 f
fi
