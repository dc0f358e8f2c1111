#!/usr/bin/env bash
# Prepares, on this machine, what scripts/device-check.sh needs on a GPU machine that has no
# Rust toolchain and no network: a release `ascent`, the GPU test binaries (stripped), and
# Debian's Vulkan loader (libvulkan1, unpacked there), packed into device-kit/ (git-ignored;
# carried with the tree: `carry: ["device-kit"]`): bin.tar.xz (about 17 MB; 62 MB unpacked), gl/,
# commit. Run it from a clean build of the commit to be measured; it prints the kit's size (the
# device tool carries at most 64 MiB with the tree). About 4 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
kit=device-kit
rm -rf "$kit" && mkdir -p "$kit/bin" "$kit/gl"
cargo build --release --quiet
# The GPU tests, built without debug info so that they travel small.
CARGO_PROFILE_TEST_DEBUG=false CARGO_PROFILE_TEST_STRIP=true \
  cargo test --no-run --quiet --message-format=json \
  --test gpu_forward --test gpu_ops --test gpu_split --test gpu_device --test gpu_host --test gpu_f16 \
  --test gpu_subgroup --test golden \
  | python3 -c '
import json, shutil, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["kind"] == ["test"]:
        shutil.copy(m["executable"], "device-kit/bin/test-" + m["target"]["name"])
'
cp target/release/ascent "$kit/bin/ascent"
strip "$kit/bin/ascent" || true
o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
mkdir -p /tmp/amd64/partial
# shellcheck disable=SC2086
apt-get $o update -qq
# shellcheck disable=SC2086
(cd "$kit/gl" && apt-get $o download -qq libvulkan1)
git rev-parse HEAD > "$kit/commit"
ls -la "$kit/bin" "$kit/gl"
tar -cJf "$kit/bin.tar.xz" -C "$kit" bin
rm -rf "$kit/bin"
du -sh "$kit"
