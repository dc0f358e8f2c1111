#!/usr/bin/env bash
# Fuzzes the parsers and the config validator with cargo-fuzz (docs/FUZZ.md):
#
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#
# Default: 600 s for each of scene_file, geodetic_csv, sbs, feed, config and weights, one after the
# other.
# Installs a nightly toolchain and cargo-fuzz when missing, builds every target once, seeds each
# corpus (fuzz/corpus/TARGET: the committed seed-* files plus the repository's examples and test
# fixtures), then runs libFuzzer with a memory cap (-rss_limit_mb, which also caps one malloc), a
# per-input timeout and a per-target -max_len. Exits 1 when any target crashed, ran out of memory
# or timed out, after printing the input that did it (fuzz/artifacts/TARGET/...); logs are in
# fuzz/logs/TARGET.log.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-600}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene_file geodetic_csv sbs feed config weights)
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]" >&2
  exit 2
fi

max_len() {
  case "$1" in
    scene_file | geodetic_csv | sbs | feed) echo 4096 ;;
    config) echo 1024 ;;
    # Large enough for the small fixtures (tests/fixtures/*small*.safetensors) to be read whole.
    weights) echo 131072 ;;
    *) echo "unknown target $1 (scene_file, geodetic_csv, sbs, feed, config, weights)" >&2; return 1 ;;
  esac
}
for t in "${targets[@]}"; do max_len "$t" >/dev/null; done

if ! rustup run nightly rustc --version >/dev/null 2>&1; then
  echo "== installing the nightly toolchain (cargo-fuzz needs it)"
  rustup toolchain install nightly --profile minimal
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "== installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi

echo "== building the fuzz targets"
cargo +nightly fuzz build

# Seeds from the repository, re-copied each run (untracked; only seed-* files are committed);
# a file longer than the target's -max_len is cut to it. Nothing named quickstart is used.
seed() { # seed TARGET FILE...
  local dir="fuzz/corpus/$1" limit
  limit="$(max_len "$1")"
  shift
  mkdir -p "$dir"
  for f in "$@"; do
    [ -f "$f" ] || continue
    case "$f" in *quickstart*) continue ;; esac
    if [ "$(stat -c %s "$f")" -le "$limit" ]; then
      cp "$f" "$dir/repo-$(basename "$f")"
    else # its first -max_len bytes (text: whole lines), as libFuzzer would read no more
      case "$f" in
        *.txt | *.csv) head -c "$limit" "$f" | sed '$d' >"$dir/repo-cut-$(basename "$f")" ;;
        *) head -c "$limit" "$f" >"$dir/repo-cut-$(basename "$f")" ;;
      esac
    fi
  done
}
seed scene_file examples/*.txt
seed geodetic_csv examples/*.csv
seed weights tests/fixtures/*.safetensors
seed sbs tests/fixtures/adsb/*.json

mkdir -p fuzz/logs
failed=()
summary=()
for t in "${targets[@]}"; do
  mkdir -p "fuzz/corpus/$t" "fuzz/artifacts/$t"
  before="$(ls "fuzz/artifacts/$t")"
  log="fuzz/logs/$t.log"
  echo "== fuzzing $t for ${seconds} s (log: $log)"
  status=0
  cargo +nightly fuzz run "$t" "fuzz/corpus/$t" -- \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
    $( [ -f "fuzz/dicts/$t.dict" ] && echo "-dict=fuzz/dicts/$t.dict" ) -print_final_stats=1 >"$log" 2>&1 || status=$?
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  secs="$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)"
  corpus="$(find "fuzz/corpus/$t" -type f | wc -l)"
  new="$(comm -13 <(echo "$before") <(ls "fuzz/artifacts/$t") | grep -v '^slow-unit-' || true)"
  if [ "$status" -ne 0 ] || [ -n "$new" ]; then
    failed+=("$t")
    echo "!! $t failed (exit $status); the end of $log:"
    tail -40 "$log"
    for a in $new; do echo "!! input: fuzz/artifacts/$t/$a"; done
    summary+=("| $t | ${secs:-?} | ${runs:-?} | $corpus | FAILED: ${new:-exit $status} |")
  else
    summary+=("| $t | ${secs:-?} | ${runs:-?} | $corpus | 0 |")
  fi
done

echo
echo "$(date -u +%Y-%m-%d): ascent's sources (src/, Cargo.*) at $(git log -1 --format=%h -- src Cargo.toml Cargo.lock)$(git diff --quiet HEAD -- src Cargo.toml Cargo.lock || echo ' plus uncommitted changes'), harness at $(git log -1 --format=%h -- fuzz scripts/fuzz.sh)"
echo "| target | seconds | executions | corpus files | crashes |"
echo "| --- | --- | --- | --- | --- |"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED: ${failed[*]}" >&2
  exit 1
fi
