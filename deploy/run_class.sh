#!/usr/bin/env bash
# Host one class on this machine: N jacobian-tutor backends on 127.0.0.1, nginx in front
# with sticky routing (a student stays on one backend), one shared progress database.
#
#   deploy/run_class.sh                      # 4 backends, students open http://THIS-HOST:8080/
#   BACKENDS=2 LISTEN=127.0.0.1:8080 deploy/run_class.sh
#   deploy/run_class.sh -- --lesson manipulability   # extra flags for every backend
#
# Settings (environment variables):
#   BACKENDS         number of tutor processes (default 4; one per ~10 students moving
#                    their arms at once, see docs/classroom.md)
#   LISTEN           address:port nginx listens on (default 0.0.0.0:8080: the lab network)
#   CLASS_DIR        where the database, logs and nginx files go (default ./class)
#   CLASS_CODE       the class access code (default: random, printed); NO_CODE=1: none
#   INSTRUCTOR_CODE  the code that opens the dashboard (default: random, printed)
#   TUTOR            the tutor command (default jacobian-tutor; e.g. "python3 -m jacobian_tutor")
#   NGINX            the nginx binary (default: nginx on PATH, else /usr/sbin/nginx)
#   PUBLIC_NAMES     host names students open, space-separated (default: this machine's
#                    hostname); requests naming another host are refused (addresses and
#                    localhost always pass)
#
# Every backend gets the same codes and the same --db file: SQLite in WAL mode lets
# several processes on one machine share it, and the instructor's CSV export (from any
# backend) covers the whole class. Ctrl-C stops nginx and every backend.
set -euo pipefail
umask 077  # the database, the logs (they hold the codes) and nginx's files: owner only

here="$(cd "$(dirname "$0")" && pwd)"
BACKENDS="${BACKENDS:-4}"
LISTEN="${LISTEN:-0.0.0.0:8080}"
CLASS_DIR="${CLASS_DIR:-./class}"
read -r -a tutor <<<"${TUTOR:-jacobian-tutor}"
NGINX="${NGINX:-$(command -v nginx || echo /usr/sbin/nginx)}"
PYTHON="${PYTHON:-python3}"

if [ "${1:-}" = "--" ]; then shift; fi
extra=("$@")

code() {  # a random code from the tutor's alphabet (no 0/O, 1/I)
  "$PYTHON" -c "import secrets; print(''.join(secrets.choice('ABCDEFGHJKLMNPQRSTUVWXYZ23456789') for _ in range($1)))"
}
# The codes reach the backends through their environment, not their command lines (which
# every user of the machine can read in the process list).
if [ -n "${NO_CODE:-}" ]; then
  code_flags=(--no-code)
  shown_code="none (NO_CODE=1)"
else
  CLASS_CODE="${CLASS_CODE:-$(code 6)}"
  export JACOBIAN_TUTOR_CODE="$CLASS_CODE"
  code_flags=()
  shown_code="$CLASS_CODE"
fi
INSTRUCTOR_CODE="${INSTRUCTOR_CODE:-$(code 10)}"
export JACOBIAN_TUTOR_INSTRUCTOR_CODE="$INSTRUCTOR_CODE"

if ! [ -x "$NGINX" ] && ! command -v "$NGINX" >/dev/null; then
  echo "run_class: nginx not found (apt-get install -y nginx, or set NGINX=...)" >&2
  exit 2
fi
case "$BACKENDS" in
  "" | *[!0-9]* | 0) echo "run_class: BACKENDS must be a positive number, got '$BACKENDS'" >&2; exit 2 ;;
esac
listening() {  # whether something accepts connections at LISTEN (via loopback if 0.0.0.0)
  local probe="${LISTEN%:*}"
  case "$probe" in 0.0.0.0 | "[::]" | "*") probe=127.0.0.1 ;; esac
  probe="${probe#[}"; probe="${probe%]}"
  (exec 3<>"/dev/tcp/$probe/${LISTEN##*:}") 2>/dev/null
}
if listening; then
  echo "run_class: $LISTEN is already in use (another nginx or class?); set LISTEN=..." >&2
  exit 1
fi
mkdir -p "$CLASS_DIR"
CLASS_DIR="$(cd "$CLASS_DIR" && pwd)"
db="$CLASS_DIR/progress.sqlite3"

pids=()
cleanup() {
  trap - EXIT INT TERM
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# 1. The backends: 127.0.0.1 only (students reach them through nginx), a free port each;
#    the port actually bound is read from the "serving at" line each one prints.
backends=()
addresses=()
read -r -a public_names <<<"${PUBLIC_NAMES:-$(hostname 2>/dev/null || true)}"
name_flags=()
server_names=()
for name in ${public_names[@]+"${public_names[@]}"}; do
  name_flags+=(--public-name "$name")
  server_names+=(--server-name "$name")
done
for i in $(seq 1 "$BACKENDS"); do
  log="$CLASS_DIR/backend-$i.log"
  "${tutor[@]}" serve --workers 1 --host 127.0.0.1 --port 0 --db "$db" \
    ${name_flags[@]+"${name_flags[@]}"} \
    ${code_flags[@]+"${code_flags[@]}"} ${extra[@]+"${extra[@]}"} >"$log" 2>&1 &
  pids+=($!)
done
for i in $(seq 1 "$BACKENDS"); do
  log="$CLASS_DIR/backend-$i.log"
  port=""
  for _ in $(seq 1 600); do  # up to 60 s (the first start imports pinocchio)
    port="$(sed -n 's|.*serving at http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$log" | head -n 1)"
    [ -n "$port" ] && break
    if ! kill -0 "${pids[$((i - 1))]}" 2>/dev/null; then break; fi
    sleep 0.1
  done
  if [ -z "$port" ]; then
    echo "run_class: backend $i did not start; its log ($log):" >&2
    cat "$log" >&2
    exit 1
  fi
  backends+=(--backend "127.0.0.1:$port")
  addresses+=("127.0.0.1:$port")
done

# 2. nginx in front, with its own config, pid, logs and temp files in CLASS_DIR.
"$PYTHON" "$here/render_nginx_conf.py" --listen "$LISTEN" "${backends[@]}" \
  ${server_names[@]+"${server_names[@]}"} \
  -o "$CLASS_DIR/nginx.conf"
"$NGINX" -c "$CLASS_DIR/nginx.conf" -p "$CLASS_DIR/" -e "$CLASS_DIR/error.log" \
  -g 'daemon off;' &
pids+=($!)
for _ in $(seq 1 100); do  # until nginx accepts connections (up to 10 s)
  if listening || ! kill -0 "${pids[-1]}" 2>/dev/null; then break; fi
  sleep 0.1
done
if ! listening; then
  echo "run_class: nginx did not start; $CLASS_DIR/error.log:" >&2
  cat "$CLASS_DIR/error.log" >&2 2>/dev/null || true
  exit 1
fi

host="${LISTEN%:*}"
[ "$host" = "0.0.0.0" ] && host="$(hostname -I 2>/dev/null | awk '{print $1}')"
echo "run_class: $BACKENDS backends (${addresses[*]}) behind nginx"
echo "run_class: students open http://${host:-THIS-MACHINE}:${LISTEN##*:}/"
echo "run_class: class code: $shown_code   instructor code: $INSTRUCTOR_CODE"
echo "run_class: progress in $db; logs in $CLASS_DIR (Ctrl-C stops everything)"
wait "${pids[-1]}"  # until nginx exits or Ctrl-C
