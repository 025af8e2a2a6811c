# Sourced by the end-to-end tests: starts "$server" on a port the OS picks, logging to
# "$out/server.log", and sets $pid and $port.
source "$(dirname "${BASH_SOURCE[0]}")/server_lib.sh"
start_server "$out/server.log"
