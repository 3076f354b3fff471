#!/usr/bin/env bash
# The core is no_std without alloc, proved two ways (.ci/run):
#  1. no dependency of pardyn-core, as built for firmware (no features), turns on a `std` or
#     `alloc` feature (cargo tree; proc macros run on the host and are left out);
#  2. it builds for a Cortex-M4F (thumbv7em-none-eabihf), a target that has no standard library
#     at all; where rustup cannot install that target here, it says so and builds for the host.
set -euo pipefail
cd "$(dirname "$0")/.."
target=thumbv7em-none-eabihf
tree=$(cargo tree -p pardyn-core -e features,normal,no-proc-macro --prefix none)
if grep -E 'feature "(std|alloc)"' <<< "$tree"; then
  echo "pardyn-core: the dependencies above turn on std or alloc"
  exit 1
fi
echo "pardyn-core: $(grep -c ' v[0-9]' <<< "$(sort -u <<< "$tree")") crates in its tree, none with std or alloc"
if rustup target list --installed 2> /dev/null | grep -qx "$target" || rustup target add "$target" > /dev/null 2>&1; then
  cargo build --quiet --release -p pardyn-core --target "$target"
  echo "pardyn-core: built for $target (no standard library on that target)"
else
  echo "pardyn-core: rustup cannot install $target here; built without std for the host instead"
  cargo build --quiet --release -p pardyn-core
fi
