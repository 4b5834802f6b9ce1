# A coordinator and N workers on one container host (Docker Compose or podman-compose).
# Tested by deploy/test/container-e2e.sh with podman-compose (ctest -L container).
#   docker compose -f deploy/compose.yaml up --build --scale worker=4      # or podman-compose
#   tolgrasp submit examples/parts/l_bracket.json -c localhost:50050 --wait
# The coordinator finds the workers through the engine's DNS: the service name `worker`
# resolves to every replica's address, and dns:/// targets are re-resolved every
# --resolve-interval, so `--scale worker=N` changes take effect without restarting it.
# The coordinator's port is published on 127.0.0.1 only (the API has no authentication); set
# TOLGRASP_BIND=0.0.0.0 to publish it on every interface. TOLGRASP_IMAGE picks another image
# (the test uses one built from host binaries), TOLGRASP_PORT another host port.
name: tolgrasp
services:
  worker:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: ${TOLGRASP_IMAGE:-tolgrasp:0.1.0}
    command: ["tolgrasp-worker", "--listen", "0.0.0.0:50051", "--insecure"]
    deploy:
      replicas: 2
    stop_grace_period: 5s
    restart: unless-stopped

  coordinator:
    image: ${TOLGRASP_IMAGE:-tolgrasp:0.1.0}
    depends_on: [worker]
    command:
      - tolgrasp-coordinator
      - --listen=0.0.0.0:50050
      - --insecure  # plaintext; see docs/operations.md "Security" for TLS and --tokens
      - --workers=dns:///worker:50051
      - --db=/var/lib/tolgrasp/data/coordinator.db
      - --resolve-interval=5
    environment:
      TOLGRASP_HEALTH_PORT: "50050"   # the image's HEALTHCHECK asks the coordinator's port
    ports:
      - "${TOLGRASP_BIND:-127.0.0.1}:${TOLGRASP_PORT:-50050}:50050"
    # The image creates /var/lib/tolgrasp/data owned by its user tolgrasp (uid 999), so a new
    # named volume mounted there starts out owned by it and the coordinator can create its
    # database.
    volumes:
      - coordinator-data:/var/lib/tolgrasp/data
    stop_grace_period: 10s
    restart: unless-stopped

volumes:
  coordinator-data:
