#!/usr/bin/env bash
# The C ABI's stage of CI (issue 44, docs/C.md):
#
# 1. include/ascent.h is what capi/src makes (cbindgen, the version scripts/c-header.sh pins,
#    installed into target/tools when missing), and the crate's own tests (`cargo test -p
#    ascent-capi`: every error path, predict and the session against the library);
# 2. `scripts/install-c.sh` into a temporary prefix (the dev profile: the test build's artifacts);
# 3. with nothing but `pkg-config --cflags --libs ascent` (and `ascent-static`), compiled with
#    -Wall -Wextra -Wpedantic -Werror: the header alone as C11 and as C++17,
#    examples/c/predict.c (dynamic and static), docs/C.md's worked example, examples/cpp/session.cpp,
#    capi/tests/c/errors.c (a NULL pointer, a wrong size, an unknown model, a bad safetensors
#    file: each its status and message);
# 4. their outputs against the CLI's: predict.c and the worked example against
#    `ascent predict --backend cpu` on examples/kbtp-sample.txt (1e-5 km), session.cpp's alerts
#    against `ascent watch --out-jsonl` on a SIMULATED replay with scripted encounters (the same
#    numbers, tiers included);
# 5. each program under Valgrind's Memcheck: no error, no leak (scripts/valgrind-c.supp has the
#    one suppression and why), its output against the CLI's again.
#
# Needs cc, c++, pkg-config, python3 and valgrind. Environment: CARGO_TARGET_DIR (default
# target/), ASCENT_BIN (the CLI to compare against; default the dev build's, built if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS

for tool in cc c++ pkg-config python3 valgrind; do
    command -v "$tool" >/dev/null || { echo "ci-c: needs $tool" >&2; exit 1; }
done

bash scripts/c-header.sh --install --check
cargo test --quiet -p ascent-capi

target=$(realpath -m "${CARGO_TARGET_DIR:-target}")
if [ -z "${ASCENT_BIN:-}" ]; then
    cargo build --quiet --bin ascent
    ASCENT_BIN="$target/debug/ascent"
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ascent-ci-c.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
ASCENT_C_PROFILE=dev bash scripts/install-c.sh "$tmp/prefix"
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"

warn=(-Wall -Wextra -Wpedantic -Werror)
# The header alone, as C and as C++: it compiles, and the library it links is its version.
cat > "$tmp/header.c" <<'EOF'
#include <ascent.h>
int main(void) { return ascent_version() == ASCENT_VERSION_NUMBER ? 0 : 1; }
EOF
cp "$tmp/header.c" "$tmp/header.cpp"
cc -std=c11 "${warn[@]}" "$tmp/header.c" $(pkg-config --cflags --libs ascent) -o "$tmp/header-c"
c++ -std=c++17 "${warn[@]}" "$tmp/header.cpp" $(pkg-config --cflags --libs ascent) -o "$tmp/header-cpp"
"$tmp/header-c"
"$tmp/header-cpp"
# docs/C.md's worked example, as the page has it.
awk '/^<!-- scripts\/ci-c.sh compiles the next block as forecast.c -->$/ { grab = 1; next }
     grab && /^```c$/ { on = 1; next }
     on && /^```$/ { exit }
     on { print }' docs/C.md > "$tmp/forecast.c"
[ -s "$tmp/forecast.c" ] || { echo "ci-c: no worked example in docs/C.md" >&2; exit 1; }
cc -std=c11 "${warn[@]}" "$tmp/forecast.c" $(pkg-config --cflags --libs ascent) -o "$tmp/forecast"
cc -std=c11 "${warn[@]}" examples/c/predict.c $(pkg-config --cflags --libs ascent) -o "$tmp/predict"
cc -std=c11 "${warn[@]}" examples/c/predict.c $(pkg-config --cflags --libs ascent-static) -o "$tmp/predict-static"
c++ -std=c++17 "${warn[@]}" examples/cpp/session.cpp $(pkg-config --cflags --libs ascent) -o "$tmp/session"
cc -std=c11 "${warn[@]}" capi/tests/c/errors.c $(pkg-config --cflags --libs ascent) -o "$tmp/errors"
if ldd "$tmp/predict-static" | grep -q libascent; then
    echo "ci-c: the static build links libascent.so" >&2
    exit 1
fi
echo "ci-c: the header (C11, C++17), docs/C.md's example, both examples and errors.c compiled with ${warn[*]}"
printf 'not safetensors' > "$tmp/bad.safetensors"
"$tmp/errors" "$tmp/bad.safetensors" > "$tmp/errors.txt" || { cat "$tmp/errors.txt" >&2; exit 1; }

# Forecasts against `ascent predict --backend cpu`.
scene=examples/kbtp-sample.txt
"$ASCENT_BIN" predict --backend cpu --format json "$scene" > "$tmp/cli.json" 2>/dev/null
"$tmp/predict" "$scene" > "$tmp/predict.json"
python3 scripts/c-compare.py predict "$tmp/predict.json" "$tmp/cli.json"
"$tmp/predict-static" "$scene" > "$tmp/predict-static.json"
python3 scripts/c-compare.py predict "$tmp/predict-static.json" "$tmp/cli.json"
"$tmp/forecast" "$scene" > "$tmp/forecast.txt"
python3 scripts/c-compare.py rows "$tmp/forecast.txt" "$tmp/cli.json"

# Alerts against `ascent watch --out-jsonl`: 6 minutes of SIMULATED KBTP traffic with a scripted
# head-on encounter every 2 minutes; and its first 45 s for the run under Valgrind.
"$ASCENT_BIN" simulate --sbs "$tmp/traffic.sbs" --hours 0.1 --seed 3 >/dev/null 2>&1
python3 scripts/encounter-replay.py "$tmp/traffic.sbs" "$tmp/replay.sbs" --every-s 120 >/dev/null
first=$(head -1 "$tmp/replay.sbs" | cut -d, -f8)
awk -F, -v first="$first" '{ split($8, t, ":"); split(first, f, ":");
    if ((t[1] - f[1]) * 3600 + (t[2] - f[2]) * 60 + (t[3] - f[3]) < 45) print }' \
    "$tmp/replay.sbs" > "$tmp/short.sbs"
for log in replay short; do
    "$ASCENT_BIN" watch --sbs-file "$tmp/$log.sbs" --speed max --backend cpu \
        --out-jsonl "$tmp/$log.jsonl" 2>/dev/null
done
"$tmp/session" "$tmp/replay.sbs" > "$tmp/session.jsonl"
python3 scripts/c-compare.py alerts "$tmp/session.jsonl" "$tmp/replay.jsonl"

# Memcheck. Valgrind has no AVX-512, so the CPU backend runs its AVX2 kernels there: the
# forecasts are compared within 1e-5 km, the alerts' numbers within 1e-4 (times in s). The
# session runs on one thread (the pair's helper spins between calls, slow under Valgrind).
vg=(valgrind --quiet --error-exitcode=1 --leak-check=full --show-leak-kinds=definite,indirect,possible
    --errors-for-leak-kinds=definite,indirect,possible --suppressions=scripts/valgrind-c.supp)
"${vg[@]}" "$tmp/header-c"
"${vg[@]}" "$tmp/errors" "$tmp/bad.safetensors" > "$tmp/errors-vg.txt" || { cat "$tmp/errors-vg.txt" >&2; exit 1; }
"${vg[@]}" "$tmp/forecast" "$scene" > "$tmp/forecast-vg.txt"
python3 scripts/c-compare.py rows "$tmp/forecast-vg.txt" "$tmp/cli.json"
"${vg[@]}" "$tmp/predict" "$scene" > "$tmp/predict-vg.json"
python3 scripts/c-compare.py predict "$tmp/predict-vg.json" "$tmp/cli.json"
"${vg[@]}" "$tmp/session" "$tmp/short.sbs" h11-k5 1 > "$tmp/session-vg.jsonl"
python3 scripts/c-compare.py alerts "$tmp/session-vg.jsonl" "$tmp/short.jsonl" 1e-4
echo "ci-c: clean under Valgrind (header check, errors.c, worked example, predict.c, session.cpp)"
echo "ci-c: done in $((SECONDS - start)) s"
