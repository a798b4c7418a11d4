# One image for every jettison service (router, coordinator, recorder, dynamics, cfd).
# Build it with docker/build.sh, which prepares the build context (docker/.context):
#   deps/        wheels of every dependency, made on the host by `pip wheel`, and
#                requirements.txt: the project's runtime requirements
#   project/     the jettison wheel: installed as a regular (non-editable) package
#   constraints.txt  the versions of the host environment, so both compute alike
#   ca.crt       the CA bundle that the host's pip trusts (for INSTALL_FROM=pypi)
#   entrypoint.sh, router.py
ARG BASE=python:3.11-slim
FROM ${BASE}
# build.sh removes the untagged images that carry this label (earlier builds).
LABEL org.jettison.image=service

# wheels: install offline from deps/ (no index reached during the build);
# pypi: fetch the dependencies from the package index, verifying TLS with ca.crt.
ARG INSTALL_FROM=wheels
# The host's pip configuration does not exist in here, and neither do its local
# package folders: nothing but what this file says configures pip.
ENV PIP_CONFIG_FILE=/dev/null PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1 \
    PYTHONUNBUFFERED=1 LANG=C.UTF-8

# dartpy loads libGL; gmsh loads GLU, Xcursor, Xft, Xinerama and gomp. The local
# base (build-base.sh) has them; a stock python image gets them from apt.
RUN python3 -c "import ctypes; [ctypes.CDLL(n) for n in ('libGL.so.1', 'libGLU.so.1', \
'libXcursor.so.1', 'libXft.so.2', 'libXinerama.so.1', 'libgomp.so.1')]" 2>/dev/null \
    || (apt-get update && apt-get install -y --no-install-recommends libgl1 libglu1-mesa \
        libxcursor1 libxft2 libxinerama1 libgomp1 && rm -rf /var/lib/apt/lists/*)

COPY ca.crt constraints.txt /opt/jettison-build/
COPY deps/ /opt/jettison-build/deps/
RUN python3 -m venv /opt/jettison \
    && if [ "$INSTALL_FROM" = wheels ]; then \
           /opt/jettison/bin/pip install --no-index --find-links /opt/jettison-build/deps \
               -c /opt/jettison-build/constraints.txt -r /opt/jettison-build/deps/requirements.txt; \
       fi \
    && rm -rf /opt/jettison-build/deps

# The project last: a change to it rebuilds only this layer.
COPY project/ /opt/jettison-build/project/
RUN if [ "$INSTALL_FROM" = wheels ]; then \
        /opt/jettison/bin/pip install --no-index --no-deps /opt/jettison-build/project/*.whl; \
    else \
        /opt/jettison/bin/pip install --cert /opt/jettison-build/ca.crt \
            -c /opt/jettison-build/constraints.txt /opt/jettison-build/project/*.whl; \
    fi \
    && /opt/jettison/bin/pip check \
    && /opt/jettison/bin/python -c "import dartpy, gmsh, zenoh, mcap, numba, jettison.services.dynamics.participant" \
    && rm -rf /opt/jettison-build

COPY entrypoint.sh router.py /opt/jettison-docker/
ENV PATH=/opt/jettison/bin:$PATH
ENTRYPOINT ["/opt/jettison-docker/entrypoint.sh"]
CMD ["--help"]
