#!/usr/bin/env bash
# The documentation site: write the generated tables (scripts/docs.py), then build it strictly into site/, or
# serve it on http://127.0.0.1:8000 with `scripts/docs.sh serve` (rebuilt as pages change).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python3 "$ROOT/uav_setup/env.py" --set-up || exit 2
cd "$ROOT"
"$ROOT/.venv/bin/python" scripts/docs.py
export NO_MKDOCS_2_WARNING=1
if [ "${1:-build}" = "serve" ]; then
  exec "$ROOT/.venv/bin/mkdocs" serve --strict --dev-addr 127.0.0.1:8000
fi
exec "$ROOT/.venv/bin/mkdocs" build --strict --site-dir "$ROOT/site"
