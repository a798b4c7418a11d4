# One jettison run: a Zenoh router, the coordinator, the recorder and the dynamics
# (the CFD service with the profile `aero`), all on the host's network and all
# with the same run id. The MCAP lands on the host in $JETTISON_OUT/$JETTISON_RUN_ID.mcap.
#
#   JETTISON_OUT=$PWD/out JETTISON_NO_AERO=1 docker compose -f docker/docker-compose.yml up
#   docker compose -f docker/docker-compose.yml down
#
# docs/docker.md lists the environment variables. Compose file format 3.9 is read
# by docker-compose 1.29 (Debian bookworm) and by `docker compose` v2 alike.
version: "3.9"

x-service: &service
  image: ${JETTISON_IMAGE:-jettison:latest}
  network_mode: host
  environment: &environment
    JETTISON_SCENARIO: ${JETTISON_SCENARIO:-standard}
    JETTISON_RUN_ID: ${JETTISON_RUN_ID:-standard}
    JETTISON_NO_AERO: ${JETTISON_NO_AERO:-0}
    JETTISON_ZENOH_MODE: ${JETTISON_ZENOH_MODE:-client}
    JETTISON_ZENOH_CONNECT: ${JETTISON_ZENOH_CONNECT:-tcp/127.0.0.1:7447}
    JETTISON_ZENOH_LISTEN: ${JETTISON_ZENOH_LISTEN:-tcp/127.0.0.1:0}
  volumes:
    # Scenario files: the repository's config/ unless JETTISON_SCENARIO_DIR names another
    # folder; JETTISON_SCENARIO=/scenarios/x.toml then runs x.toml from it.
    - ${JETTISON_SCENARIO_DIR:-../config}:/scenarios:ro
  depends_on:
    router:
      condition: service_healthy

services:
  router:
    image: ${JETTISON_IMAGE:-jettison:latest}
    network_mode: host
    command: ["router"]
    environment:
      JETTISON_RUN_ID: ${JETTISON_RUN_ID:-standard}
      JETTISON_ROUTER_LISTEN: ${JETTISON_ROUTER_LISTEN:-tcp/127.0.0.1:7447}
      # Leave when the run's coordinator has left: `up` then ends with the run.
      JETTISON_ROUTER_UNTIL_RUN_ENDS: ${JETTISON_ROUTER_UNTIL_RUN_ENDS:-1}
    healthcheck:
      # Healthy once the router accepts connections on its (first) endpoint.
      test: ["CMD", "python", "-c", "import os, socket; e = os.environ['JETTISON_ROUTER_LISTEN'].split(',')[0].split('/')[1]; h, p = e.rsplit(':', 1); socket.create_connection((h.replace('0.0.0.0', '127.0.0.1').strip('[]'), int(p)), 2).close()"]
      interval: 1s
      timeout: 3s
      retries: 60

  recorder:
    <<: *service
    command: ["recorder"]
    user: "${JETTISON_UID:-0}:${JETTISON_GID:-0}"
    environment:
      <<: *environment
      JETTISON_MCAP_DIR: /out
    volumes:
      - ${JETTISON_OUT:-./out}:/out
      - ${JETTISON_SCENARIO_DIR:-../config}:/scenarios:ro

  dynamics:
    <<: *service
    command: ["dynamics"]

  cfd:
    <<: *service
    command: ["cfd"]
    profiles: ["aero"]
    environment:
      <<: *environment
      # Compiled Numba kernels and converged t0 flows outlive the container: without
      # this every run recompiles (~1 min) and re-converges its t0 flow (~5 min, coarse).
      # The kernels go to /cache/numba/<hash of the services' source> (services/kernel_cache.py),
      # so a rebuilt image with changed code never runs the old kernels.
      NUMBA_CACHE_DIR: /cache/numba
      JETTISON_CACHE_DIR: /cache
    volumes:
      - ${JETTISON_SCENARIO_DIR:-../config}:/scenarios:ro
      - jettison-cache:/cache

  coordinator:
    <<: *service
    command: ["coordinator"]
    environment:
      <<: *environment
      JETTISON_OBSERVERS: ${JETTISON_OBSERVERS:-recorder}

volumes:
  jettison-cache: {}   # `down -v` removes it
