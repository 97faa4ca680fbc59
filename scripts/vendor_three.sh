#!/usr/bin/env bash
# Refreshes the three.js that `mobman view` embeds in its pages (assets/three/): the `three`
# package from the npm registry at VERSION (default: the one recorded in assets/three/VERSION),
# its ES module build (three.module.js and the three.core.js it imports) and its MIT licence.
#
#   scripts/vendor_three.sh            # re-fetch the recorded version (check: no diff after)
#   scripts/vendor_three.sh 0.188.0    # move to another version, then rebuild and run tests/view.rs
set -euo pipefail
cd "$(dirname "$0")/.."
dest=assets/three
version="${1:-$(sed -n 's/^version: //p' "$dest/VERSION")}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "three@$version" >/dev/null && tar xzf three-*.tgz)
for f in three.module.js three.core.js; do
    cp "$work/package/build/$f" "$dest/$f"
done
cp "$work/package/LICENSE" "$dest/LICENSE"
{
    echo "package: three (npm registry), MIT licence (LICENSE)"
    echo "version: $version"
    echo "files: build/three.module.js, build/three.core.js"
    (cd "$dest" && sha256sum three.module.js three.core.js) | sed 's/^/sha256: /'
} > "$dest/VERSION"
echo "assets/three: three $version"
