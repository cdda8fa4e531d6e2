# Sourced by build_wheel.sh, test_all.sh and pgo_profile.sh: the CPU the Rust code is compiled for.
# The highest level the building machine has: x86-64-v4 (v3 plus AVX-512 F/BW/CD/DQ/VL: Intel
# Skylake-SP / AMD Zen 4 and later), else x86-64-v3 (AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE:
# Intel Haswell / AMD Zen and later), else baseline x86-64. Each gives the same trajectories bit for
# bit (no fast-math, so no fused or reordered float operations); the higher the faster (README,
# "Benchmarks"). The tests run the code that ships: test_all.sh compiles with the same flags (one
# cargo cache for both).
#   TENDON_ENV_PORTABLE=1       baseline x86-64: a wheel for any x86-64 machine
#   TENDON_ENV_CPU=x86-64-v3    a level of your choice (at most this machine's, to run it here)
# RUSTFLAGS set by the caller, even empty, win. TENDON_ENV_CPU_LEVEL names the level compiled for
# (empty: the caller's RUSTFLAGS; pgo.sh picks the profile by it). The extension carries the level
# it was compiled for (its target features), and the package refuses to load it on a CPU below
# that level with an ImportError that says so (python/tendon_env/_cpu.py), instead of SIGILL.
TENDON_ENV_CPU_LEVEL=""
if [ -z "${RUSTFLAGS+set}" ]; then
    TENDON_ENV_CPU_LEVEL=x86-64
    if [ -n "${TENDON_ENV_PORTABLE:-}" ]; then
        :
    elif [ -n "${TENDON_ENV_CPU:-}" ]; then
        case "$TENDON_ENV_CPU" in x86-64 | x86-64-v3 | x86-64-v4) TENDON_ENV_CPU_LEVEL=$TENDON_ENV_CPU ;; *)
            echo "cpu_target.sh: TENDON_ENV_CPU must be x86-64, x86-64-v3 or x86-64-v4, got '$TENDON_ENV_CPU'" >&2
            return 2 2>/dev/null || exit 2
            ;;
        esac
    elif [ "$(uname -m)" = x86_64 ] && [ -r /proc/cpuinfo ]; then
        cpu_flags=" $(grep -m1 '^flags' /proc/cpuinfo | cut -d: -f2) "
        cpu_has() { for f in "$@"; do case "$cpu_flags" in *" $f "*) ;; *) return 1 ;; esac; done; }
        # v2 (cx16 popcnt pni=SSE3 ssse3 sse4_1 sse4_2) and v3 (abm = LZCNT in /proc/cpuinfo)
        if cpu_has cx16 popcnt pni ssse3 sse4_1 sse4_2 avx avx2 bmi1 bmi2 f16c fma abm movbe xsave; then
            TENDON_ENV_CPU_LEVEL=x86-64-v3
            if cpu_has avx512f avx512bw avx512cd avx512dq avx512vl; then
                TENDON_ENV_CPU_LEVEL=x86-64-v4
            fi
        fi
        unset cpu_flags
        unset -f cpu_has
    fi
    if [ "$TENDON_ENV_CPU_LEVEL" != x86-64 ]; then
        export RUSTFLAGS="-C target-cpu=$TENDON_ENV_CPU_LEVEL"
        echo "==> compiling for $TENDON_ENV_CPU_LEVEL (TENDON_ENV_PORTABLE=1 for a portable build)"
    fi
fi
if [ -z "$TENDON_ENV_CPU_LEVEL" ]; then
    case " ${RUSTFLAGS:-} " in  # the caller's flags: the level their target-cpu names, if one
        *"target-cpu=x86-64-v4"*) TENDON_ENV_CPU_LEVEL=x86-64-v4 ;;
        *"target-cpu=x86-64-v3"*) TENDON_ENV_CPU_LEVEL=x86-64-v3 ;;
    esac
fi
export TENDON_ENV_CPU_LEVEL
