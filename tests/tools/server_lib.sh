# Sourced by the end-to-end tests. start_server LOG [ARGS...] starts "$server" on a port the
# OS picks with ARGS, logging to LOG, and sets $pid and $port; gives up after 15 s
# (START_TENTHS tenths of a second when set).
start_server() {
  local log=$1
  shift
  "$server" --listen 127.0.0.1:0 "$@" 2>"$log" &
  pid=$!
  port=
  for _ in $(seq "${START_TENTHS:-150}"); do
    # The log may not exist yet (the server's shell opens it): not an error under set -e.
    port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$log" 2>/dev/null || true)
    [ -n "$port" ] && break
    sleep 0.1
  done
  [ -n "$port" ] || { cat "$log"; echo "server did not start"; exit 1; }
}
