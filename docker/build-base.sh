#!/usr/bin/env bash
# Builds the local base image `jettison-base:bookworm` from Debian packages, for
# machines that reach Debian's archive but no image registry (the Dockerfile's
# usual base, python:3.11-slim, needs one). A bookworm minbase with Python and the
# shared libraries that dartpy (libGL) and gmsh (GLU, Xcursor, Xft, Xinerama, gomp)
# load, imported into docker as one layer.
#
#   docker/build-base.sh [TAG]        (root; needs debootstrap and a running dockerd)
#   JETTISON_DEBIAN_MIRROR=...        the archive to bootstrap from (default deb.debian.org)
#
# An image that already exists under TAG is kept: delete it to rebuild.
set -euo pipefail

tag="${1:-jettison-base:bookworm}"
mirror="${JETTISON_DEBIAN_MIRROR:-http://deb.debian.org/debian}"
packages="python3,python3-venv,python3-pip,ca-certificates,libgl1,libopengl0,libglu1-mesa,\
libxcursor1,libxft2,libxinerama1,libgomp1"

if docker image inspect "$tag" >/dev/null 2>&1; then
    echo "build-base: $tag exists, kept"
    exit 0
fi
command -v debootstrap >/dev/null || {
    echo "build-base: debootstrap is missing: apt-get install -y debootstrap" >&2
    exit 1
}

root="$(mktemp -d /tmp/jettison-base.XXXXXX)"
trap 'rm -rf "$root"' EXIT
debootstrap --variant=minbase --include="$packages" bookworm "$root" "$mirror"
# The image needs no package lists nor downloaded .debs: smaller, and nothing stale.
rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/archives/*.deb
tar -C "$root" -c . | docker import \
    --change 'ENV LANG=C.UTF-8' --change 'CMD ["/bin/bash"]' - "$tag"
echo "build-base: imported $tag"
