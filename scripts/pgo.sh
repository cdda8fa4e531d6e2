# Sourced by the release builds of the extension (scripts/build_wheel.sh), after
# scripts/cpu_target.sh: profile-guided optimisation from a committed profile
# pgo/<level>.profdata (pgo/README.md), one per CPU level. Appends -Cprofile-use to RUSTFLAGS when
# a profile was made with this rustc and these RUSTFLAGS (another compiler or CPU level compiles
# other code, which the profile's symbols and hashes would not match); otherwise it says so and
# builds without. TENDON_ENV_PGO=0: never. Same trajectories bit for bit: PGO changes code layout
# and inlining, never a float operation.
# What a profile is for, and what pgo/<level>.made-for records: the compiler and the RUSTFLAGS
# before -Cprofile-use (scripts/pgo_profile.sh writes it with this function).
pgo_fingerprint() { echo "$(rustc -V); RUSTFLAGS='${RUSTFLAGS:-}'"; }
pgo_name="${TENDON_ENV_CPU_LEVEL:-x86-64}"
pgo_profile="$(pwd)/pgo/$pgo_name.profdata"
pgo_build="$(pgo_fingerprint)"
if [ "${TENDON_ENV_PGO:-1}" != 0 ]; then
    pgo_made_for="$(cat "pgo/$pgo_name.made-for" 2>/dev/null || true)"
    if [ -f "$pgo_profile" ] && [ "$pgo_made_for" = "$pgo_build" ]; then
        # With the profile LLVM knows that the small loops of a 4-dof chain (nalgebra's LU
        # solves, column axpys) run 1-4 times, and by default vectorizes loops expected to run
        # fewer than 16 times only as masked iterations (the tail folded into AVX masks, whose
        # stores the next iteration's loads wait for). With the threshold at 2 they are costed
        # as ordinary loops: scalar, or vectors with a scalar remainder. The same operations on
        # the same values: bit-identical. Measured in pgo/README.md.
        export RUSTFLAGS="${RUSTFLAGS:+$RUSTFLAGS }-Cprofile-use=$pgo_profile -Cllvm-args=-vectorizer-min-trip-count=2"
        echo "==> profile-guided build (pgo/$pgo_name.profdata)"
    else
        echo "==> not profile-guided: no pgo/$pgo_name.profdata made for this build, $pgo_build" \
            "(it is for: ${pgo_made_for:-nothing}; bash scripts/pgo_profile.sh makes one)"
    fi
fi
