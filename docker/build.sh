#!/usr/bin/env bash
# Builds the jettison image (every service in one image) from this checkout.
#
#   docker/build.sh [--base IMAGE] [--tag TAG] [--from wheels|pypi]
#
#   --base  the image to build on (default: $JETTISON_BASE or python:3.11-slim;
#           docker/build-base.sh makes jettison-base:bookworm where no registry is reachable)
#   --tag   the image's name (default: $JETTISON_IMAGE or jettison:latest)
#   --from  wheels (default): the host's pip makes wheels of every dependency into
#           docker/.context/deps (kept between builds, so a rebuild downloads
#           nothing new) and the image installs them with no index at all;
#           pypi: pip inside the build fetches them, trusting the host's CA bundle.
#   PYTHON  the host interpreter whose pip makes the wheels and whose installed
#           versions the image pins (default: python3)
set -euo pipefail
cd "$(dirname "$0")/.."

base="${JETTISON_BASE:-python:3.11-slim}"
tag="${JETTISON_IMAGE:-jettison:latest}"
from=wheels
while [ $# -gt 0 ]; do
    case "$1" in
        --base) base="$2"; shift 2 ;;
        --tag) tag="$2"; shift 2 ;;
        --from) from="$2"; shift 2 ;;
        *) echo "build: unknown argument $1" >&2; exit 2 ;;
    esac
done
case "$from" in wheels|pypi) ;; *) echo "build: --from wheels or pypi, not $from" >&2; exit 2 ;; esac
python="${PYTHON:-python3}"
ctx="docker/.context"
[ "$from" = pypi ] && ctx="docker/.context-pypi"
mkdir -p "$ctx/deps" "$ctx/project"

# The host pip's CA bundle: the pip `cert` setting, else PIP_CERT, else Debian's bundle.
cert="$("$python" -m pip config get global.cert 2>/dev/null || true)"
cert="${cert:-${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}}"
cp "$cert" "$ctx/ca.crt"
cp docker/entrypoint.sh docker/router.py "$ctx/"
# The host environment's versions pin the image's (links to local files cannot travel).
"$python" -m pip freeze --exclude-editable | grep -v -e ' @ ' -e '^-e' >"$ctx/constraints.txt"

rm -f "$ctx"/project/*.whl
"$python" -m pip wheel --quiet --no-deps --wheel-dir "$ctx/project" .
project_wheel="$(ls "$ctx"/project/jettison-*.whl)"

if [ "$from" = wheels ]; then
    image_python="$(docker run --rm --network none --entrypoint python3 "$base" \
        -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    host_python="$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    if [ "$image_python" != "$host_python" ]; then
        echo "build: $base has Python $image_python, the host $host_python: host wheels" \
             "would not fit; use --from pypi" >&2
        exit 1
    fi
    # --find-links on the cache itself: wheels made before are found, not downloaded.
    "$python" -m pip wheel --quiet --wheel-dir "$ctx/deps" --find-links "$ctx/deps" \
        -c "$ctx/constraints.txt" "$project_wheel"
    rm -f "$ctx"/deps/jettison-*.whl
    # The project's runtime requirements: what the image's first pip step installs.
    "$python" - "$project_wheel" >"$ctx/deps/requirements.txt" <<'EOF'
import sys
from importlib.metadata import PathDistribution
from zipfile import Path as ZipPath

info = next(p for p in ZipPath(sys.argv[1]).iterdir() if p.name.endswith(".dist-info"))
for req in PathDistribution(info).requires or []:
    if "extra ==" not in req:
        print(req)
EOF
else
    rm -f "$ctx"/deps/*
    touch "$ctx/deps/.empty"
fi

# The host's network: the engine has no bridge, and pip (--from pypi) needs the index.
docker build --network host --force-rm --build-arg BASE="$base" --build-arg INSTALL_FROM="$from" \
    -t "$tag" -f docker/Dockerfile "$ctx"
# A rebuild leaves the previous image untagged: remove those, and only those.
docker image prune --force --filter label=org.jettison.image=service >/dev/null
echo "build: $tag from $base (dependencies from $from)"
