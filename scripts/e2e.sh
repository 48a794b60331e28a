#!/usr/bin/env bash
# The end-to-end page test: serves www/ on a free port in the background (stopped on
# exit), then runs each e2e/*.test.mjs against it (all of them, failing if any fails).
# Build the page first (make web).
# Extra environment is passed on (E2E_NO_DRAW=1 runs the negative control).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

[ -f "www/pkg/$CRATE.js" ] || { echo "e2e: www/pkg is missing: run make web first" >&2; exit 1; }
mkdir -p "$TARGET_DIR"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server "$port" --bind 127.0.0.1 --directory www >"$TARGET_DIR/e2e-server.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/', timeout=1)" 2>/dev/null; then break; fi
  kill -0 "$server" 2>/dev/null || { echo "e2e: the web server died:" >&2; cat "$TARGET_DIR/e2e-server.log" >&2; exit 1; }
  sleep 0.1
done
status=0
BASE_URL="http://127.0.0.1:$port/" node e2e/page.test.mjs || status=1
BASE_URL="http://127.0.0.1:$port/" node e2e/robot-hands.test.mjs || status=1
BASE_URL="http://127.0.0.1:$port/" node e2e/sweep.test.mjs || status=1
# The lecture tools: the planner worker, presentation mode, PNG export, framing, the 18 closings.
BASE_URL="http://127.0.0.1:$port/" node e2e/slides.test.mjs || status=1
exit "$status"
