# Zenith's images, from Debian 12 (pulled, or made by docker/base-image.sh where no
# registry is reachable):
#   build    the tool chain, the sources, the build tree; sets up and builds exactly as a
#            fresh machine does (tools/setup-debian.sh, make build) and runs the tests
#            (ZENITH_TEST=0 skips them)
#   runtime  (the default) the base image, the shared libraries Zenith loads, `zenith`,
#            `zenith_container`, the components library and config/, as user zenith
#
#   docker build --network host -f docker/Dockerfile -t zenith .
#   docker run --rm zenith                 # the demo
#   docker build --network host -f docker/Dockerfile --target build -t zenith:build .
#   docker run --rm zenith:build make test
ARG BASE_IMAGE=debian:12

FROM ${BASE_IMAGE} AS build
# ZENITH_TEST=0 (make docker-test, after the same tests ran on the host): only what the
# runtime image ships is built, and no test runs.
ARG ZENITH_TEST=1
ENV DEBIAN_FRONTEND=noninteractive
# What the base image has, before anything is added: the runtime stage has it too.
RUN dpkg-query -W -f '${Package}\n' >/base-packages.txt \
 && apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates make \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src/zenith
COPY tools/setup-debian.sh tools/setup-debian.sh
RUN if [ "$ZENITH_TEST" = 1 ]; then tools/setup-debian.sh; else tools/setup-debian.sh --without-browser; fi \
 && rm -rf /var/lib/apt/lists/*
COPY . .
# One step from the sources to what the runtime stage takes (every step of a Docker
# storage driver without overlays copies the whole tree).
RUN if [ "$ZENITH_TEST" = 1 ]; then make build PRESET=release && ctest --preset release; \
    else cmake --preset release >/dev/null \
      && cmake --build --preset release --target zenith zenith_container zenith_components; fi \
 && cmake --install build/release --prefix /opt/zenith \
 && rm -rf /opt/zenith/include /opt/zenith/lib/cmake /opt/zenith/lib/*.a \
 && install -m 755 tools/demo.sh /opt/zenith/bin/zenith-demo \
 && docker/runtime-closure.sh /opt/zenith /runtime /base-packages.txt

FROM ${BASE_IMAGE} AS runtime
# The base image's own packages stay as they are (pull or make it anew for updates; an
# upgrade here would add a layer of 120 MB); the libraries below come from the build
# stage's packages.
COPY --from=build /runtime/ /
COPY --from=build /opt/zenith /opt/zenith
RUN ldconfig \
 && ! ldd /opt/zenith/bin/zenith /opt/zenith/bin/zenith_container /opt/zenith/lib/*.so* | grep 'not found' \
 && useradd --system --uid 10001 --user-group --home-dir /var/lib/zenith --create-home zenith \
 && install -d -o zenith -g zenith /var/lib/zenith/maps
ENV PATH=/opt/zenith/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    ZENITH_HEALTH_FILE=/tmp/zenith-health \
    ZENITH_DDS_CONFIG=""
USER zenith
WORKDIR /var/lib/zenith
# Healthy: the container's components are in the states they were launched to, reported
# within the last 10 s (see zenith_container --help). Containers running another command
# (`zenith monitor`) have no report: disable the check for them.
HEALTHCHECK --interval=5s --timeout=3s --start-period=15s --retries=3 \
  CMD ["zenith_container", "--check-health", "/tmp/zenith-health"]
CMD ["zenith-demo", "/opt/zenith"]
# Last: a new revision changes no layer above.
ARG ZENITH_VERSION=0.1.0
ARG ZENITH_REVISION=unknown
ARG ZENITH_SOURCE=unknown
LABEL org.opencontainers.image.title="Zenith" \
      org.opencontainers.image.description="Indoor localization from ceiling landmarks: components and tools" \
      org.opencontainers.image.version="${ZENITH_VERSION}" \
      org.opencontainers.image.revision="${ZENITH_REVISION}" \
      org.opencontainers.image.source="${ZENITH_SOURCE}" \
      org.opencontainers.image.base.name="debian:12"
