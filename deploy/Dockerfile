# tolgrasp container image: one image with all three programs (tolgrasp, tolgrasp-worker,
# tolgrasp-coordinator); compose.yaml and k8s/ pick the program with the command.
# Tested by deploy/test/container-e2e.sh (ctest -L container), which builds the `prebuilt`
# target (runtime-base + host binaries). The `build` stage of the default target is NOT run by
# the tests: compiling inside it takes ~20+ min on 2 cores. From the repository root:
#   podman build --format docker -f deploy/Dockerfile -t tolgrasp:0.1.0 .     # or docker build
# Targets:
#   build     Debian 12 with the build tools (scripts/setup); compiles the three programs.
#   prebuilt  the runtime image with binaries built outside it: the context must hold
#             prebuilt/{tolgrasp,tolgrasp-worker,tolgrasp-coordinator} built on Debian 12
#             (deploy/test/build-image.sh stages that context from a host build tree).
#   runtime   (default, last) the runtime image with the binaries of the build stage.
# The runtime image holds only the shared libraries the programs load (no compiler, no -dev
# packages), runs as the unprivileged user tolgrasp (uid 999), and has a HEALTHCHECK that asks
# the gRPC health service of the program it runs (`tolgrasp health`, on $TOLGRASP_HEALTH_PORT:
# 50051 for a worker, set it to 50050 for a coordinator).
FROM debian:bookworm AS build
WORKDIR /src
# The project's own setup script installs every build dependency (Debian packages only).
COPY scripts/setup scripts/setup
RUN scripts/setup && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DTOLGRASP_BUILD_BENCH=OFF \
 && cmake --build /build -j "$(nproc)" --target tolgrasp tolgrasp-worker tolgrasp-coordinator \
 && mkdir -p /out \
 && install -m 0755 -s /build/client/tolgrasp /build/worker/tolgrasp-worker \
      /build/coordinator/tolgrasp-coordinator /out/

FROM debian:bookworm-slim AS runtime-base
# Runtime libraries of the three programs (their -dev packages are build-only); the list is
# what `ldd` shows the binaries need, checked by deploy/test/container-e2e.sh (no "not found").
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libsqlite3-0 libcairo2 libdxflib3 \
      libssl3 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libmujoco2.2.2 ca-certificates \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin
# A fixed uid/gid so volumes can be prepared for it (k8s fsGroup: 999). The data directory
# exists and belongs to tolgrasp, so a named volume mounted there starts out writable by it.
RUN groupadd --system --gid 999 tolgrasp \
 && useradd --system --uid 999 --gid 999 --home-dir /var/lib/tolgrasp --create-home tolgrasp \
 && install -d -o tolgrasp -g tolgrasp /var/lib/tolgrasp/data
COPY examples /usr/share/tolgrasp/examples
USER tolgrasp
WORKDIR /var/lib/tolgrasp
EXPOSE 50050 50051
ENV TOLGRASP_HEALTH_PORT=50051
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD tolgrasp health "localhost:${TOLGRASP_HEALTH_PORT}" --timeout 4 || exit 1
# Default: a worker on all interfaces. The coordinator overrides the command.
CMD ["tolgrasp-worker", "--listen", "0.0.0.0:50051", "--insecure"]

FROM runtime-base AS prebuilt
COPY prebuilt/tolgrasp prebuilt/tolgrasp-worker prebuilt/tolgrasp-coordinator /usr/local/bin/

FROM runtime-base AS runtime
COPY --from=build /out/tolgrasp /out/tolgrasp-worker /out/tolgrasp-coordinator /usr/local/bin/
