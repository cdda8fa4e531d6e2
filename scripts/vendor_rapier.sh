#!/usr/bin/env bash
# The rapier patch set (patches/rapier/README.md): vendor/rapier3d-f64 is the published crate
# rapier3d-f64 (the version Cargo.toml pins) plus patches/rapier/*.patch applied in name order;
# Cargo.toml's [patch.crates-io] builds against it.
#
#   bash scripts/vendor_rapier.sh          regenerate vendor/rapier3d-f64 (after an upgrade, or a new patch)
#   bash scripts/vendor_rapier.sh --check  exit 1 unless vendor/rapier3d-f64 equals published + patches
#   bash scripts/vendor_rapier.sh --diff   print the edits in vendor/rapier3d-f64 not yet in a patch
#                                          (write a new patch: --diff > patches/rapier/NNNN-name.patch,
#                                          then put its description above the first `diff` line)
#
# The published source comes from `cargo vendor` in a scratch project (checksums verified against
# the registry's index; needs the registry, as any build does). Upgrading rapier: change the
# version below and in Cargo.toml, run this, rebase the patches that no longer apply.
set -euo pipefail
cd "$(dirname "$0")/.."
crate=rapier3d-f64
version=0.36.1
dest=vendor/$crate
mode="${1:-write}"
case "$mode" in write | --check | --diff) ;; *)
    echo "usage: $0 [--check | --diff]" >&2
    exit 2
    ;;
esac
grep -q "^$crate = { version = \"=$version\"" Cargo.toml || {
    echo "$0: Cargo.toml does not pin $crate =$version (this script's version): update one of them" >&2
    exit 2
}

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/probe/src"
touch "$tmp/probe/src/lib.rs"
cat >"$tmp/probe/Cargo.toml" <<EOF
[package]
name = "vendor-probe"
version = "0.0.0"
edition = "2021"
[dependencies]
$crate = "=$version"
[workspace]
EOF
(cd "$tmp/probe" && cargo vendor --quiet --versioned-dirs "$tmp/registry" >/dev/null)
cp -r "$tmp/registry/$crate-$version" "$tmp/a"
rm "$tmp/a/.cargo-checksum.json"

for p in patches/rapier/*.patch; do
    [ -e "$p" ] || continue
    patch -d "$tmp/a" -p1 -s --forward --no-backup-if-mismatch <"$p" || {
        echo "$0: $p does not apply to $crate $version (rebase it)" >&2
        exit 1
    }
done
if [ "$mode" = --diff ]; then  # published + the patches so far, against the working tree
    cp -r "$dest" "$tmp/b"
    (cd "$tmp" && diff -ruN a b | sed -E 's/^(---|[+]{3}) ([^\t]+)\t.*/\1 \2/') || true
    exit 0
fi
if [ "$mode" = --check ]; then
    if ! diff -r "$tmp/a" "$dest" >"$tmp/check.txt"; then
        cat "$tmp/check.txt" >&2
        echo "$0: $dest differs from $crate $version + patches/rapier/*.patch (above);" \
            "turn the edits into a patch (--diff) or regenerate it (no argument)" >&2
        exit 1
    fi
    echo "$dest = $crate $version + $(ls patches/rapier/*.patch 2>/dev/null | wc -l) patches"
    exit 0
fi
rm -rf "$dest"
mkdir -p "$(dirname "$dest")"
cp -r "$tmp/a" "$dest"
echo "wrote $dest ($crate $version + $(ls patches/rapier/*.patch 2>/dev/null | wc -l) patches)"
