# A coordinator and N workers on one Docker host. UNTESTED (no Docker where this was written).
#   docker compose -f deploy/compose.yaml up --build --scale worker=4
#   tolgrasp submit examples/parts/l_bracket.json -c localhost:50050 --wait
# The coordinator finds the workers through Docker's DNS: the service name `worker` resolves
# to every replica's address, and dns:/// targets are re-resolved every --resolve-interval, so
# `--scale worker=N` changes take effect without restarting the coordinator.
name: tolgrasp
services:
  worker:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: tolgrasp:0.1.0
    command: ["tolgrasp-worker", "--listen", "0.0.0.0:50051", "--insecure"]
    deploy:
      replicas: 2
    stop_grace_period: 5s
    restart: unless-stopped

  coordinator:
    image: tolgrasp:0.1.0
    depends_on: [worker]
    command:
      - tolgrasp-coordinator
      - --listen=0.0.0.0:50050
      - --insecure  # plaintext; see docs/operations.md "Security" for TLS and --tokens
      - --workers=dns:///worker:50051
      - --db=/var/lib/tolgrasp/data/coordinator.db
      - --resolve-interval=5
    ports:
      - "50050:50050"
    volumes:
      - coordinator-data:/var/lib/tolgrasp/data
    stop_grace_period: 10s
    restart: unless-stopped

volumes:
  coordinator-data:
