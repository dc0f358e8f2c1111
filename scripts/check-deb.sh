#!/usr/bin/env bash
# The Debian packages (scripts/build-deb.sh), checked as a user would meet them: both build; the
# amd64 one installs here with `dpkg -i`, `ascent --version` and `man ascent-watch` work, the
# completions and the settings are where Debian looks for them, `systemd-analyze verify` accepts
# the unit, lintian reports no error on either package, installing starts no service and leaves
# the unit disabled, and `dpkg --purge` removes every file, the settings included. Needs root,
# dpkg, lintian, man-db and systemd (for systemd-analyze), and what scripts/build-deb.sh needs
# (the aarch64 cross toolchain for arm64). PROFILE=dev packages the test build's binaries (CI).
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in dpkg lintian man systemd-analyze; do
  command -v "$tool" >/dev/null || {
    echo "check-deb: no $tool (apt-get install dpkg lintian man-db systemd)" >&2
    exit 2
  }
done
[ "$(id -u)" = 0 ] || { echo "check-deb: dpkg -i needs root" >&2; exit 2; }
if dpkg-query -W -f='${Status}' ascent 2>/dev/null | grep -q 'ok installed'; then
  echo "check-deb: a package named ascent is already installed here; purge it first" >&2
  exit 2
fi
target_dir=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
out=${OUT:-$target_dir/deb}
start=$SECONDS
say() { echo "== $* ($((SECONDS - start)) s)"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

say "1/5 build the amd64 and arm64 packages"
OUT=$out bash scripts/build-deb.sh amd64 arm64
debs=("$out"/ascent_*_amd64.deb "$out"/ascent_*_arm64.deb)
for deb in "${debs[@]}"; do
  [ -f "$deb" ] || fail "no $deb"
  dpkg-deb --info "$deb" | grep -E '^ (Package|Version|Architecture|Depends):'
done

say "2/5 lintian (errors fail; warnings printed)"
for deb in "${debs[@]}"; do
  lintian --tag-display-limit 0 "$deb" 2>/dev/null | tee "$out/lintian-$(basename "$deb" .deb).txt" || true
  if grep -q '^E:' "$out/lintian-$(basename "$deb" .deb).txt"; then fail "lintian reports errors on $deb"; fi
done

say "3/5 install the amd64 package"
# What runs before, to check that installing starts nothing.
units_before=$(systemctl list-units --type=service --state=running --no-legend 2>/dev/null | sort || true)
installed=1
trap '[ "$installed" = 1 ] && dpkg --purge ascent >/dev/null 2>&1 || true' EXIT
dpkg -i "${debs[0]}"
getent passwd ascent >/dev/null || fail "no system user ascent"
[ "$(getent passwd ascent | cut -d: -f7)" = /usr/sbin/nologin ] || fail "user ascent has a login shell"
ascent --version | grep -q '^ascent ' || fail "ascent --version: $(ascent --version)"
man -P cat ascent-watch 2>/dev/null | grep -q -- '--sbs' || fail "man ascent-watch does not show --sbs"
man -P cat ascent >/dev/null 2>&1 || fail "man ascent"
for f in /usr/share/bash-completion/completions/ascent /usr/share/zsh/vendor-completions/_ascent \
  /usr/share/fish/vendor_completions.d/ascent.fish /etc/default/ascent; do
  [ -s "$f" ] || fail "no $f"
done
bash -c 'source /usr/share/bash-completion/completions/ascent && complete -p ascent' >/dev/null \
  || fail "the bash completion does not register"
ascent predict --backend cpu examples/kbtp-sample.txt >/dev/null 2>&1 || fail "the installed ascent does not predict"

say "4/5 the unit: systemd-analyze verify, not enabled, nothing started"
systemd-analyze verify /lib/systemd/system/ascent-watch.service
# The nightly fine-tuning's units beside it (not in the package: they need a checkout).
systemd-analyze verify packaging/systemd/ascent-learn.service packaging/systemd/ascent-learn.timer
if [ -d /run/systemd/system ]; then
  [ "$(systemctl is-enabled ascent-watch.service 2>/dev/null || true)" = disabled ] || fail "the unit is not left disabled"
  systemctl is-active --quiet ascent-watch.service && fail "installing started ascent-watch"
  units_after=$(systemctl list-units --type=service --state=running --no-legend 2>/dev/null | sort || true)
  [ "$units_before" = "$units_after" ] || fail "the running services changed: $(diff <(echo "$units_before") <(echo "$units_after"))"
else
  echo "(systemd is not PID 1 here: the unit was verified, not started; no service runs)"
  [ ! -e /etc/systemd/system/multi-user.target.wants/ascent-watch.service ] || fail "installing enabled the unit"
fi
# The settings expand to a command line `ascent watch` accepts.
(
  set -a
  source /etc/default/ascent
  set +a
  # shellcheck disable=SC2086 # the unit splits them the same way
  timeout 5 ascent watch $ASCENT_FEED $ASCENT_FIELD $ASCENT_OPTIONS --help >/dev/null
) || fail "/etc/default/ascent does not make an ascent watch command line"

say "5/5 purge removes it"
dpkg --purge ascent
installed=0
left=$(dpkg-deb -c "${debs[0]}" | awk '{print substr($6, 2)}' | grep -v '/$' | while read -r f; do [ -e "$f" ] && echo "$f"; done || true)
[ -z "$left" ] || fail "purge left: $left"
[ ! -e /var/lib/ascent ] || fail "purge left /var/lib/ascent"
say "ok"
