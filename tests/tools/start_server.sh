# Sourced by the end-to-end tests: starts "$server" on a port the OS picks, logging to
# "$out/server.log", and sets $pid and $port; gives up after 10 s.
"$server" --listen 127.0.0.1:0 2>"$out/server.log" &
pid=$!
port=
for _ in $(seq 100); do
  port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$out/server.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$out/server.log"; echo "server did not start"; exit 1; }
