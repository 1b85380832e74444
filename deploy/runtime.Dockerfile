# The runtime image of ./bpe compose --up and tests/containers (deploy/images.sh runtime BIN):
# the programs already built on the host (build/release/bin, Debian 12 too), on debian:12 with
# only the libraries they load. The context is a folder images.sh fills (bin/, bpe-entry,
# cyclonedds/, scenarios/), not the repository. deploy/Dockerfile builds the same from source.
FROM debian:12
# Its own layer, cached by the daemon: rebuilt only when this list changes.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libspdlog1.10 libfmt9 libyaml-cpp0.7 libddsc0debian libcpp-httplib0.11 gnuplot-nox >/dev/null \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/archives/*.deb
COPY bpe-entry /usr/local/bin/bpe-entry
COPY cyclonedds /opt/bpe/cyclonedds
COPY scenarios /opt/bpe/scenarios
COPY bin/ /usr/local/bin/
# Every library a program needs is in the image (else the build stops here, naming it).
RUN for p in /usr/local/bin/bpe-world /usr/local/bin/bpe-agent /usr/local/bin/bpe-leader \
             /usr/local/bin/bpe-monitor; do \
      if ldd "$p" | grep 'not found'; then echo "$p: a library is missing" >&2; exit 1; fi; \
    done
WORKDIR /opt/bpe
ENV CYCLONEDDS_URI=file:///opt/bpe/cyclonedds/loopback.xml
ENTRYPOINT []
