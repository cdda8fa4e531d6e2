# Sourced by the release builds of the extension (scripts/build_wheel.sh), after
# scripts/cpu_target.sh: profile-guided optimisation from the committed profile
# pgo/tendon.profdata (pgo/README.md). Appends -Cprofile-use to RUSTFLAGS when the profile was made
# with this rustc and these RUSTFLAGS (another compiler or CPU level compiles other code, which the
# profile's symbols and hashes would not match); otherwise it says so and builds without.
# TENDON_ENV_PGO=0: never. Same trajectories bit for bit: PGO changes code layout and inlining,
# never a float operation.
# What a profile is for, and what pgo/made-for records: the compiler and the RUSTFLAGS before
# -Cprofile-use (scripts/pgo_profile.sh writes it with this function).
pgo_fingerprint() { echo "$(rustc -V); RUSTFLAGS='${RUSTFLAGS:-}'"; }
pgo_profile="$(pwd)/pgo/tendon.profdata"
pgo_build="$(pgo_fingerprint)"
if [ "${TENDON_ENV_PGO:-1}" != 0 ] && [ -f "$pgo_profile" ]; then
    pgo_made_for="$(cat pgo/made-for 2>/dev/null || true)"
    if [ "$pgo_made_for" = "$pgo_build" ]; then
        export RUSTFLAGS="${RUSTFLAGS:+$RUSTFLAGS }-Cprofile-use=$pgo_profile"
        echo "==> profile-guided build (pgo/tendon.profdata)"
    else
        echo "==> not profile-guided: pgo/tendon.profdata is for $pgo_made_for, this build is" \
            "$pgo_build (bash scripts/pgo_profile.sh makes a profile for it)"
    fi
fi
