# A throwaway PostgreSQL 15 cluster for the test suites (sourced by tests/test_cli_db.sh):
# initdb under /tmp, a server on a Unix socket only (no TCP), as a non-root user (CI runs as
# root: the server refuses to, so it runs as nobody), trust authentication for the socket.
#   pg_start   sets PG_URL (and PG_DIR); returns 1 with the reason in PG_WHY
#   pg_stop    stops the server and removes the cluster (call it from the suite's EXIT trap)
PGBIN=${PGBIN:-/usr/lib/postgresql/15/bin}
PG_DIR="" PG_URL="" PG_WHY=""
PG_AS=()

pg_start() {
    if [ ! -x "$PGBIN/initdb" ] || [ ! -x "$PGBIN/pg_ctl" ]; then
        PG_WHY="no PostgreSQL 15 server ($PGBIN/initdb missing: Debian package postgresql)"
        return 1
    fi
    PG_DIR=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-pg.XXXXXX") || { PG_WHY="mktemp failed"; return 1; }
    PG_AS=()
    if [ "$(id -u)" -eq 0 ]; then
        if ! id nobody >/dev/null 2>&1; then
            PG_WHY="running as root and there is no user 'nobody' to run the server as"
            return 1
        fi
        PG_AS=(runuser -u nobody --)
        chown nobody "$PG_DIR" && chmod 755 "$PG_DIR"
    fi
    if ! "${PG_AS[@]}" "$PGBIN/initdb" -D "$PG_DIR/data" -A trust -U tg8a --no-sync \
        >"$PG_DIR/initdb.log" 2>&1; then
        PG_WHY="initdb failed: $(tail -n 2 "$PG_DIR/initdb.log" | tr '\n' ' ')"
        return 1
    fi
    # fsync stays on: the kill -9 tests are about what a commit guarantees
    if ! "${PG_AS[@]}" "$PGBIN/pg_ctl" -D "$PG_DIR/data" -l "$PG_DIR/server.log" -w -t 30 \
        -o "-k $PG_DIR -c listen_addresses= -c max_connections=40" start >/dev/null 2>&1; then
        PG_WHY="the server did not start: $(tail -n 3 "$PG_DIR/server.log" 2>/dev/null | tr '\n' ' ')"
        return 1
    fi
    if ! "$PGBIN/createdb" -h "$PG_DIR" -U tg8a line >/dev/null 2>&1; then
        PG_WHY="createdb failed"
        return 1
    fi
    PG_URL="postgresql:///line?host=$PG_DIR&user=tg8a"
    return 0
}

pg_stop() {
    [ -n "$PG_DIR" ] || return 0
    if [ -f "$PG_DIR/data/postmaster.pid" ]; then
        "${PG_AS[@]}" "$PGBIN/pg_ctl" -D "$PG_DIR/data" -m fast -w -t 20 stop >/dev/null 2>&1
    fi
    rm -rf "$PG_DIR"
    PG_DIR=""
}
