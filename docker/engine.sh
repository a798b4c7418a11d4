#!/usr/bin/env bash
# Starts or stops a docker engine for jettison's compose runs, on machines where
# none runs as a system service. The engine has no default bridge and no iptables
# rules: every container uses the host's network, so all traffic stays on 127.0.0.1.
#
#   docker/engine.sh start   starts dockerd unless one answers already; prints
#                            "started" (this script owns it) or "running" (not ours)
#   docker/engine.sh stop    stops the dockerd that `start` started, and only that one
#
# JETTISON_DOCKERD_STATE (default /run/jettison-dockerd) holds its pid and log.
set -euo pipefail

state="${JETTISON_DOCKERD_STATE:-/run/jettison-dockerd}"
pidfile="$state/dockerd.pid"

start() {
    if docker info >/dev/null 2>&1; then
        echo running
        return 0
    fi
    mkdir -p "$state"
    # --bridge=none: no docker0; --iptables/--ip-masq off: nothing to route, and
    # the machine's firewall is left as it was.
    setsid dockerd --bridge=none --iptables=false --ip-masq=false \
        --pidfile "$state/dockerd.daemon.pid" >"$state/dockerd.log" 2>&1 </dev/null &
    echo $! >"$pidfile"
    for _ in $(seq 1 60); do
        if docker info >/dev/null 2>&1; then
            echo started
            return 0
        fi
        sleep 0.5
    done
    echo "engine: dockerd did not answer within 30 s; its log:" >&2
    tail -20 "$state/dockerd.log" >&2
    stop
    return 1
}

stop() {
    [ -f "$pidfile" ] || return 0
    pid="$(cat "$pidfile")"
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid"
        # dockerd stops its containers and its own containerd before it exits.
        for _ in $(seq 1 60); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.5
        done
        kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
    fi
    rm -f "$pidfile"
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
