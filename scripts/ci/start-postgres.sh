#!/usr/bin/env bash
# Start a throwaway PostgreSQL server for the tests, on loopback only, and print its URL.
#
#   export CATAPULT_TEST_POSTGRES_URL="$(bash scripts/ci/start-postgres.sh)"
#   bash scripts/ci/start-postgres.sh stop
#
# Installs Debian's `postgresql` package when no server binaries are found (needs root, as in CI).
# The cluster is the project's own (initdb in $CATAPULT_PG_DIR, default /tmp/catapult-pg, port
# $CATAPULT_PG_PORT, default 54329), not the distribution's `main` cluster, so it never collides
# with a server already running on 5432. Trust authentication is confined to 127.0.0.1.
# A role `catapult` (password `catapult`, CREATEDB: each test makes its own database) owns the
# databases `catapult_test` (admin database of the reliability tests) and `catapult_api`
# (recreated empty on every start: the API suite's run on PostgreSQL).
# Everything but the URL goes to stderr.
set -euo pipefail

PGDIR="${CATAPULT_PG_DIR:-/tmp/catapult-pg}"
PORT="${CATAPULT_PG_PORT:-54329}"
ROLE=catapult
PASSWORD=catapult
log() { echo "start-postgres: $*" >&2; }

find_bin() {
  local dir
  dir="$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1 || true)"
  [[ -n "$dir" && -x "$dir/initdb" && -x "$dir/pg_ctl" ]] && echo "$dir"
}

as_owner() {                                   # postgres refuses to run as root
  if [[ "$(id -u)" == 0 ]]; then runuser -u postgres -- "$@"; else "$@"; fi
}

BIN="$(find_bin || true)"

if [[ "${1:-start}" == "stop" ]]; then
  if [[ -n "$BIN" && -f "$PGDIR/data/postmaster.pid" ]]; then
    as_owner "$BIN/pg_ctl" -D "$PGDIR/data" -m fast -w stop >&2 || true
  fi
  exit 0
fi

if [[ -z "$BIN" ]]; then
  if [[ "$(id -u)" != 0 ]]; then
    log "no PostgreSQL server binaries and not root: install Debian's postgresql package first"; exit 1
  fi
  log "installing Debian's postgresql package"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2
  apt-get install -y -qq --no-install-recommends postgresql >&2
  BIN="$(find_bin)"
fi
log "server binaries in $BIN"

if [[ "$(id -u)" == 0 ]] && ! id postgres >/dev/null 2>&1; then
  useradd --system --home-dir "$PGDIR" --shell /usr/sbin/nologin postgres
fi
mkdir -p "$PGDIR"
[[ "$(id -u)" == 0 ]] && chown postgres: "$PGDIR"

if [[ -f "$PGDIR/data/postmaster.pid" ]] && as_owner "$BIN/pg_ctl" -D "$PGDIR/data" status >/dev/null 2>&1; then
  log "already running in $PGDIR/data"
else
  if [[ ! -f "$PGDIR/data/PG_VERSION" ]]; then
    as_owner "$BIN/initdb" -D "$PGDIR/data" --auth=trust --username=postgres --encoding=UTF8 --no-locale >&2
  fi
  rm -f "$PGDIR/data/postmaster.pid"          # a stale pid file of a killed server
  as_owner "$BIN/pg_ctl" -D "$PGDIR/data" -l "$PGDIR/server.log" -w -t 60 start \
    -o "-c listen_addresses=127.0.0.1 -p $PORT -k $PGDIR -c max_connections=200 -c fsync=off" >&2
fi

psql_admin() { as_owner "$BIN/psql" -h 127.0.0.1 -p "$PORT" -U postgres -d postgres -v ON_ERROR_STOP=1 -qAt "$@"; }
for _ in $(seq 1 30); do psql_admin -c "SELECT 1" >/dev/null 2>&1 && break; sleep 1; done

if [[ "$(psql_admin -c "SELECT 1 FROM pg_roles WHERE rolname = '$ROLE'")" != 1 ]]; then
  psql_admin -c "CREATE ROLE $ROLE LOGIN CREATEDB PASSWORD '$PASSWORD'" >&2
fi
if [[ "$(psql_admin -c "SELECT 1 FROM pg_database WHERE datname = 'catapult_test'")" != 1 ]]; then
  psql_admin -c "CREATE DATABASE catapult_test OWNER $ROLE" >&2
fi
psql_admin -c "DROP DATABASE IF EXISTS catapult_api WITH (FORCE)" >&2
psql_admin -c "CREATE DATABASE catapult_api OWNER $ROLE" >&2
log "PostgreSQL $("$BIN/postgres" --version | awk '{print $3}') on 127.0.0.1:$PORT ($PGDIR/data)"

echo "postgresql+psycopg://$ROLE:$PASSWORD@127.0.0.1:$PORT/catapult_test"
