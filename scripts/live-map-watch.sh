# Sourced by the scripts that open the live map in headless Chromium (check-live-map.sh,
# live-map-screenshot.sh): builds the binary ($ascent, in CARGO_TARGET_DIR when set), makes a
# scratch folder ($out, removed on exit with the watch), and `start_watch ARGS...` runs
# `ascent watch ARGS... --http 127.0.0.1:0` in the background with its stderr in
# $out/watch.err, setting $url once it serves and $pid; `stop_watch` ends it. Also installs the
# browser tests' puppeteer-core when missing.
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --quiet --bin ascent
ascent="${CARGO_TARGET_DIR:-target}/debug/ascent"
out="$(mktemp -d "${TMPDIR:-/tmp}/ascent-live-map.XXXXXX")"
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$out"
}
trap cleanup EXIT

start_watch() {
  # Port 0: the server picks a free one and says which on stderr.
  "$ascent" watch "$@" --http 127.0.0.1:0 2>"$out/watch.err" &
  pid=$!
  url=""
  for _ in $(seq 100); do
    url="$(grep -o 'http://127.0.0.1:[0-9]*/' "$out/watch.err" | head -1 || true)"
    [ -n "$url" ] && break
    sleep 0.1
  done
  [ -n "$url" ] || { echo "FAIL: watch --http did not start:"; cat "$out/watch.err"; exit 1; }
  (cd tests/browser && { [ -d node_modules/puppeteer-core ] || npm ci --silent --no-audit --no-fund; })
}

stop_watch() {
  kill "$pid"
  wait "$pid" 2>/dev/null || true
  pid=""
}
