#!/usr/bin/env bash
# Downloads the pinned three.js from the npm registry and checks it against assets/three/README.md.
set -euo pipefail
cd "$(dirname "$0")"
version=0.170.0
work="$(mktemp -d)"
(cd "$work" && npm pack "three@$version" --silent > /dev/null && tar xzf "three-$version.tgz")
cp "$work/package/build/three.module.min.js" "$work/package/examples/jsm/controls/OrbitControls.js" .
cp "$work/package/LICENSE" LICENSE
sed -n '/^```$/,/^```$/p' README.md | grep -v '```' | sha256sum --check
rm -rf "$work"
