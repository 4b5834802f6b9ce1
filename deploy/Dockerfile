# tolgrasp container image: one image with all three programs (tolgrasp, tolgrasp-worker,
# tolgrasp-coordinator); compose.yaml and k8s/ pick the program with the command.
# UNTESTED: Docker cannot run on the machine this was written on. Build from the repository root:
#   docker build -f deploy/Dockerfile -t tolgrasp:0.1.0 .
FROM debian:bookworm AS build
WORKDIR /src
# The project's own setup script installs every build dependency (Debian packages only).
COPY scripts/setup scripts/setup
RUN scripts/setup && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DTOLGRASP_BUILD_BENCH=OFF \
 && cmake --build /build -j "$(nproc)" --target tolgrasp tolgrasp-worker tolgrasp-coordinator \
 && install -m 0755 /build/client/tolgrasp /build/worker/tolgrasp-worker \
      /build/coordinator/tolgrasp-coordinator /usr/local/bin/

FROM debian:bookworm-slim
# Runtime libraries of the three programs (their -dev packages are build-only).
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libsqlite3-0 libcairo2 ca-certificates \
      libssl3 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /usr/local/bin/tolgrasp /usr/local/bin/tolgrasp-worker \
     /usr/local/bin/tolgrasp-coordinator /usr/local/bin/
COPY examples /usr/share/tolgrasp/examples
RUN useradd --system --home /var/lib/tolgrasp --create-home tolgrasp
USER tolgrasp
WORKDIR /var/lib/tolgrasp
EXPOSE 50050 50051
# Default: a worker on all interfaces. The coordinator overrides the command.
CMD ["tolgrasp-worker", "--listen", "0.0.0.0:50051", "--insecure"]
