# Debian 12 image that sets up, builds and tests Zenith exactly as a fresh machine does:
# the same set-up script, the same `make test`.
#   docker build -f docker/Dockerfile -t zenith .
#   docker run --rm zenith                  # runs the test suite
#   docker run --rm zenith make demo        # runs the demo
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates make && rm -rf /var/lib/apt/lists/*
WORKDIR /src/zenith
COPY tools/setup-debian.sh tools/setup-debian.sh
RUN tools/setup-debian.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN make build PRESET=release
CMD ["make", "test", "PRESET=release"]
