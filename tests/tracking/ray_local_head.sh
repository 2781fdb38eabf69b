#!/usr/bin/env bash
# Run a command against a Ray head on this machine's loopback only:
#   unshare --net tests/tracking/ray_local_head.sh PORT COMMAND...
# Inside a fresh network namespace only 127.0.0.1 exists, so Ray (which otherwise binds the
# host's outward address) listens and talks on loopback alone. A random token is made for
# Ray's token authentication (on by default since Ray 2.5x) and given to the command.
set -euo pipefail
port="$1"; shift
here="$(cd "$(dirname "$0")/../.." && pwd)"
ray="${RAY:-$here/.venv/bin/ray}"
ip link set lo up
export RAY_USAGE_STATS_ENABLED=0
RAY_AUTH_TOKEN="$(python3 -c 'import secrets; print(secrets.token_hex(16))')"
export RAY_AUTH_TOKEN
"$ray" start --head --port="$port" --num-cpus="${RAY_CPUS:-2}" --include-dashboard=false \
  --disable-usage-stats > "${TMPDIR:-/tmp}/ray_head_$port.log" 2>&1
trap '"$ray" stop --force > /dev/null 2>&1 || true' EXIT
"$@"
