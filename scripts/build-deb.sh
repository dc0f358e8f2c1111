#!/usr/bin/env bash
# The Debian packages: `ascent_VERSION_ARCH.deb` for amd64 and arm64 (docs/INSTALL.md).
#   scripts/build-deb.sh [ARCH...]        (default: amd64 arm64)
# Each holds the binary (with its embedded models), the man pages and the bash, zsh and fish
# completions generated from the clap definitions (`ascent package-docs`), the systemd unit
# ascent-watch.service with its settings /etc/default/ascent (a conffile: an upgrade keeps the
# user's), the maintainer scripts (packaging/debian/), the copyright and a changelog.
#
# Written with dpkg-deb rather than cargo-deb. cargo-deb itself is quick to get (`cargo install
# cargo-deb --locked`: 42 s, 69 crates, on the 2-core CI machine), but it is one more tool fetched
# on every CI run, the man pages and completions need this script's generation step anyway, and
# its automatic dependencies (dpkg-shlibdeps) need the target's C library registered with dpkg
# when cross-building arm64; dpkg-deb is in every Debian system, and the tree below is all a
# binary package is. The dependencies are read off the binary instead (objdump).
#
# PROFILE=dev packages the dev-profile binaries a test build already made (CI); the default,
# release, is what to ship. OUT=DIR is where the .deb files go (default target/deb).
# DEB_MAINTAINER="Name <address>" sets the Maintainer field (default: HEAD's author).
set -euo pipefail
cd "$(dirname "$0")/.."
archs=("$@")
[ ${#archs[@]} -gt 0 ] || archs=(amd64 arm64)
profile=${PROFILE:-release}
target_dir=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
out=${OUT:-$target_dir/deb}
version=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(next(p["version"] for p in json.load(sys.stdin)["packages"] if p["name"] == "ascent"))')
maintainer=${DEB_MAINTAINER:-$(git log -1 --format='%an <%ae>')}
# Reproducible: every date and mtime is HEAD's commit time.
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-$(git log -1 --format=%ct)}
flag=(); [ "$profile" = release ] && flag=(--release)
dir=$profile; [ "$profile" = dev ] && dir=debug
mkdir -p "$out"

# The man pages and completions do not depend on the architecture: the host binary writes them.
cargo build --quiet "${flag[@]}" --bin ascent
docs=$(mktemp -d "${TMPDIR:-/tmp}/ascent-deb-docs.XXXXXX")
stage=""
trap 'rm -rf "$docs" "$stage"' EXIT
"$target_dir/$dir/ascent" package-docs "$docs" 2>/dev/null

for arch in "${archs[@]}"; do
  case $arch in
    amd64) triple=x86_64-unknown-linux-gnu strip=strip objdump=objdump ;;
    arm64) triple=aarch64-unknown-linux-gnu strip=aarch64-linux-gnu-strip objdump=aarch64-linux-gnu-objdump
      export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=${CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER:-aarch64-linux-gnu-gcc} ;;
    *) echo "build-deb: unknown architecture '$arch' (amd64 or arm64)" >&2; exit 2 ;;
  esac
  if [ "$arch" = amd64 ] && [ "$(uname -m)" = x86_64 ]; then
    bin="$target_dir/$dir/ascent"   # the host build above
  else
    cargo build --quiet "${flag[@]}" --target "$triple" --bin ascent
    bin="$target_dir/$triple/$dir/ascent"
  fi
  stage=$(mktemp -d "${TMPDIR:-/tmp}/ascent-deb.XXXXXX")
  root="$stage/root"
  install -d "$root/DEBIAN" "$root/usr/bin" "$root/usr/share/man/man1" "$root/usr/share/doc/ascent" \
    "$root/usr/share/bash-completion/completions" "$root/usr/share/zsh/vendor-completions" \
    "$root/usr/share/fish/vendor_completions.d" "$root/lib/systemd/system" "$root/etc/default"
  "$strip" --strip-unneeded --remove-section=.comment --remove-section=.note -o "$root/usr/bin/ascent" "$bin"
  chmod 755 "$root/usr/bin/ascent"
  for page in "$docs"/man/*.1; do
    gzip -9n -c "$page" >"$root/usr/share/man/man1/$(basename "$page").gz"
  done
  install -m 644 "$docs/completions/ascent.bash" "$root/usr/share/bash-completion/completions/ascent"
  install -m 644 "$docs/completions/_ascent" "$root/usr/share/zsh/vendor-completions/_ascent"
  install -m 644 "$docs/completions/ascent.fish" "$root/usr/share/fish/vendor_completions.d/ascent.fish"
  install -m 644 packaging/debian/ascent-watch.service "$root/lib/systemd/system/"
  install -m 644 packaging/debian/default "$root/etc/default/ascent"
  install -m 644 packaging/debian/copyright "$root/usr/share/doc/ascent/copyright"
  install -m 644 docs/INSTALL.md "$root/usr/share/doc/ascent/README.Debian"
  {
    echo "ascent ($version) unstable; urgency=medium"
    echo
    echo "  * Built from commit $(git rev-parse --short HEAD); the project's history is its git log."
    echo
    echo " -- $maintainer  $(date -R -u -d "@$SOURCE_DATE_EPOCH")"
  } | gzip -9n >"$root/usr/share/doc/ascent/changelog.gz"
  for s in postinst prerm postrm; do install -m 755 "packaging/debian/$s" "$root/DEBIAN/$s"; done
  echo /etc/default/ascent >"$root/DEBIAN/conffiles"
  # The C library version the binary needs: the newest GLIBC_ symbol version it references.
  glibc=$("$objdump" -T "$root/usr/bin/ascent" | grep -o 'GLIBC_[0-9.]*' | sed 's/GLIBC_//' | sort -uV | tail -1)
  cat >"$root/DEBIAN/control" <<EOF
Package: ascent
Version: $version
Architecture: $arch
Maintainer: $maintainer
Installed-Size: $(du -sk --exclude=DEBIAN "$root" | cut -f1)
Depends: libc6 (>= $glibc), libgcc-s1, adduser
Recommends: mesa-vulkan-drivers
Suggests: readsb | dump1090-fa | dump1090-mutability
Section: science
Priority: optional
Description: trajectory forecasts and conflict alerts for general aviation
 ascent runs a small transformer that forecasts where the aircraft near a
 non-towered airport will fly over the next two minutes, from a live ADS-B
 feed (readsb, dump1090) or a recording, on a GPU or the CPU (NEON on
 aarch64, AVX2/AVX-512 on x86-64).
 .
 The ascent-watch service (disabled until started) serves a live map, sends
 GDL90 traffic to electronic flight bags on the Wi-Fi and records the tracks;
 it is configured in /etc/default/ascent.
EOF
  (cd "$root" && find . -type f ! -path './DEBIAN/*' -printf '%P\n' | LC_ALL=C sort | xargs md5sum) >"$root/DEBIAN/md5sums"
  chmod 644 "$root/DEBIAN/md5sums"
  find "$root" -exec touch -h -d "@$SOURCE_DATE_EPOCH" {} +
  deb="$out/ascent_${version}_${arch}.deb"
  dpkg-deb --build --root-owner-group -Zxz "$root" "$deb" >/dev/null
  echo "$deb ($(du -h "$deb" | cut -f1), $profile binary)"
  rm -rf "$stage"
  stage=""
done
