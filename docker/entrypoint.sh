#!/bin/sh
# The image's entry: `SERVICE [extra jettison-service arguments]`, configured by
# the environment (docs/docker.md lists it):
#   JETTISON_SCENARIO   a built-in scenario name (standard) or a TOML path in the container
#   JETTISON_RUN_ID     the run id, the same for every service of a run
#   JETTISON_NO_AERO    1: leave the aerodynamics out (`--no-aero`)
#   JETTISON_MCAP_DIR   recorder: folder of the MCAP (a mounted volume), file RUN_ID.mcap
#   JETTISON_OBSERVERS  coordinator: observers to wait for (space-separated; default recorder)
#   JETTISON_ZENOH_MODE / _CONNECT / _LISTEN   read by jettison's transport itself
# SERVICE `router` runs docker/router.py; with JETTISON_ROUTER_UNTIL_RUN_ENDS=1 it
# leaves when the run JETTISON_RUN_ID has ended, so that `docker compose up` ends.
set -eu

service="${1:---help}"
[ $# -gt 0 ] && shift
run_id="${JETTISON_RUN_ID:-standard}"

case "$service" in
    -h|--help)
        sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
        exit 0 ;;
    router)
        if [ "${JETTISON_ROUTER_UNTIL_RUN_ENDS:-0}" = 1 ]; then
            set -- --until-run-ends "$run_id" "$@"
        fi
        exec python /opt/jettison-docker/router.py "$@" ;;
esac

scenario="${JETTISON_SCENARIO:-standard}"
if [ ! -f "$scenario" ]; then
    scenario="$(python -c 'import sys
from jettison.scenario import builtin_scenario_path
try:
    print(builtin_scenario_path(sys.argv[1]))
except FileNotFoundError as err:
    sys.exit(f"jettison: error: JETTISON_SCENARIO={sys.argv[1]!r} is not a file in the "
             f"container, nor a built-in scenario ({err})")' "$scenario")"
fi
set -- --scenario "$scenario" --run-id "$run_id" "$@"
[ "${JETTISON_NO_AERO:-0}" = 1 ] && set -- "$@" --no-aero

case "$service" in
    recorder)
        set -- "$@" --out "${JETTISON_MCAP_DIR:-/out}/$run_id.mcap" ;;
    coordinator)
        for observer in ${JETTISON_OBSERVERS-recorder}; do
            set -- "$@" --observer "$observer"
        done ;;
esac
exec jettison service "$service" "$@"
