#!/usr/bin/env bash
# The vendored rapier3d-f64 is the published crate plus vendor/patches/*.patch, in order.
#
#   scripts/vendor_rapier.sh check    rebuild that tree in a temporary folder and compare it
#                                     with vendor/rapier3d-f64 (exit 1 on any difference)
#   scripts/vendor_rapier.sh update   replace vendor/rapier3d-f64 with that tree
#
# The published crate comes from Cargo's download cache, or is fetched from the registry
# through a throw-away project. See vendor/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-check}"
crate=rapier3d-f64
version=0.36.1

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

archive="$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"$crate-$version.crate" 2>/dev/null | head -n 1 || true)"
if [ -z "$archive" ]; then
    mkdir -p "$work/fetch/src"
    printf '[package]\nname = "fetch"\nversion = "0.0.0"\nedition = "2021"\n[dependencies]\n%s = "=%s"\n' \
        "$crate" "$version" >"$work/fetch/Cargo.toml"
    touch "$work/fetch/src/lib.rs"
    (cd "$work/fetch" && cargo fetch --quiet)
    archive="$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"$crate-$version.crate" | head -n 1)"
fi

tar -xzf "$archive" -C "$work"
tree="$work/$crate-$version"
for p in vendor/patches/*.patch; do
    patch -s -p1 --no-backup-if-mismatch -d "$tree" <"$p"
done

case "$mode" in
check)
    if diff -r "$tree" vendor/$crate >"$work/diff"; then
        echo "vendor/$crate = published $crate $version + $(ls vendor/patches/*.patch | wc -l) patches"
    else
        cat "$work/diff"
        echo "vendor/$crate differs from published $crate $version + vendor/patches (scripts/vendor_rapier.sh update rebuilds it)" >&2
        exit 1
    fi
    ;;
update)
    rm -rf vendor/$crate
    cp -r "$tree" vendor/$crate
    echo "vendor/$crate rebuilt from published $crate $version + vendor/patches"
    ;;
*)
    echo "usage: $0 [check|update]" >&2
    exit 2
    ;;
esac
