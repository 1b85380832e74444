# The bpe image built from source, for users (docker-compose up --build of a file written by
# ./bpe compose). Build context: the repository root (.dockerignore keeps build/, out/ and .git
# out). ./bpe compose --up makes the same runtime stage from binaries already built instead
# (deploy/runtime.Dockerfile), in seconds.
FROM debian:12 AS build
RUN apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build libeigen3-dev libspectra-dev libspdlog-dev \
      libyaml-cpp-dev libcli11-dev nlohmann-json3-dev cyclonedds-dev cyclonedds-tools \
      libsqlite3-dev libcpp-httplib-dev libjs-chart.js libjs-three \
    && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBPE_BUILD_TESTS=OFF \
      -DBPE_BUILD_BENCH=OFF \
 && cmake --build /build --target bpe-world bpe-agent bpe-leader bpe-monitor bpe-launch bpe-sim

# The runtime stage: the libraries the programs load, nothing else.
FROM debian:12
RUN apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libspdlog1.10 libfmt9 libyaml-cpp0.7 libddsc0debian libcpp-httplib0.11 libsqlite3-0 \
      gnuplot-nox \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/bin/ /usr/local/bin/
COPY deploy/container-entry.sh /usr/local/bin/bpe-entry
COPY scenarios /opt/bpe/scenarios
COPY deploy/cyclonedds /opt/bpe/cyclonedds
RUN for p in /usr/local/bin/bpe-*; do \
      if ldd "$p" 2>/dev/null | grep 'not found'; then echo "$p: a library is missing" >&2; exit 1; fi; \
    done
WORKDIR /opt/bpe
ENV CYCLONEDDS_URI=file:///opt/bpe/cyclonedds/loopback.xml
