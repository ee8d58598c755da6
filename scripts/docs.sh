#!/usr/bin/env bash
# The documentation site: write the generated tables (scripts/docs.py), then build it strictly into site/, or
# serve it on http://127.0.0.1:8000 with `scripts/docs.sh serve` (rebuilt as pages change), or build it and take
# the README's screenshots of it with headless Chromium (`scripts/docs.sh screenshots`; Debian's chromium).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python3 "$ROOT/uav_setup/env.py" --set-up || exit 2
cd "$ROOT"
"$ROOT/.venv/bin/python" scripts/docs.py
export NO_MKDOCS_2_WARNING=1
if [ "${1:-build}" = "serve" ]; then
  exec "$ROOT/.venv/bin/mkdocs" serve --strict --dev-addr 127.0.0.1:8000
fi
"$ROOT/.venv/bin/mkdocs" build --strict --site-dir "$ROOT/site"
if [ "${1:-build}" = "screenshots" ]; then
  port=$("$ROOT/.venv/bin/python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$ROOT/.venv/bin/python" -m http.server "$port" --bind 127.0.0.1 --directory "$ROOT/site" >/dev/null 2>&1 &
  server=$!
  trap 'kill $server' EXIT
  sleep 1
  shoot() {  # page, height, file
    chromium --headless --no-sandbox --disable-gpu --disable-background-networking --hide-scrollbars \
      --window-size="1280,$2" --screenshot="$ROOT/docs/images/$3" "http://127.0.0.1:$port/$1"
  }
  shoot "" 900 site_home.png
  shoot studies/campaign/ 2400 site_campaign.png
fi
