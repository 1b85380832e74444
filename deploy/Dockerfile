# One image for every bpe process; docker-compose.yml picks the program per service.
FROM debian:12 AS build
RUN apt-get update && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build libeigen3-dev libspdlog-dev libyaml-cpp-dev \
      libcli11-dev nlohmann-json3-dev libgtest-dev cyclonedds-dev cyclonedds-tools \
    && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBPE_BUILD_TESTS=OFF \
      -DBPE_BUILD_BENCH=OFF \
 && cmake --build /build --target bpe-world bpe-agent bpe-leader bpe-monitor bpe-launch bpe-sim

FROM debian:12
RUN apt-get update && apt-get install -y --no-install-recommends \
      libspdlog1.10 libfmt9 libyaml-cpp0.7 libddsc0debian gnuplot-nox \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/bin/ /usr/local/bin/
COPY scenarios /opt/bpe/scenarios
COPY deploy/cyclonedds /opt/bpe/cyclonedds
WORKDIR /opt/bpe
ENV CYCLONEDDS_URI=file:///opt/bpe/cyclonedds/loopback.xml
