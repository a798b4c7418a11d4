#!/usr/bin/env bash
# The docker tests: Debian's docker packages installed when missing, an engine
# started and stopped again, the images built, the no-air standard case run through
# docker compose and compared with `jettison run`. Needs root, Debian's archive and
# PyPI; a few minutes (most of it the first base image and wheel downloads).
#
#   bash docker/ci.sh            (PYTHON: the interpreter with jettison installed;
#                                 default .venv/bin/python, else python3)
set -euo pipefail
cd "$(dirname "$0")/.."

python="${PYTHON:-.venv/bin/python}"
[ -x "$python" ] || python="$(command -v python3)"
started="$(date +%s)"
status=0
JETTISON_DOCKER_TESTS=1 PYTHON="$python" "$python" -m pytest -q -p no:cacheprovider tests/docker \
    || status=$?
echo "docker/ci.sh: $(( $(date +%s) - started )) s"
exit "$status"
