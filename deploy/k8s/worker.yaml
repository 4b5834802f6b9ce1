# Workers: a Deployment of stateless pods behind a HEADLESS Service, a PodDisruptionBudget and
# a topology spread. Validated against the Kubernetes API schema and for the settings below by
# deploy/test/k8s-validate.sh (ctest -L k8s); no cluster runs where it is tested.
# The coordinator is given --workers dns:///tolgrasp-worker.<namespace>.svc.cluster.local:50051;
# a headless Service (clusterIP: None) makes that name resolve to every ready pod's IP, and the
# coordinator re-resolves it every --resolve-interval (5 s), so scaling the Deployment adds and
# removes workers.
# Threads = CPU request: --threads is read from the container's own requests.cpu (resourceFieldRef,
# rounded up to whole CPUs), so the coordinator's in-flight limit (from Info) matches the CPUs
# the pod may use; change the request and the threads follow.
# Graceful drain, in order, when a pod is deleted (scale down, node drain, rollout):
#   1. the pod leaves the Service's endpoints; preStop sleeps 6 s, longer than the coordinator's
#      --resolve-interval 5, so the coordinator has dropped the worker and sends it no new shard;
#   2. SIGTERM: the worker cancels its running shards (the coordinator re-sends them elsewhere)
#      and drains its calls for --grace 5 s;
#   3. terminationGracePeriodSeconds 15 >= 6 + 5 + margin, so it is never SIGKILLed mid-drain.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: tolgrasp-worker
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
spec:
  replicas: 4
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 1, maxSurge: 1}
  selector:
    matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
    spec:
      terminationGracePeriodSeconds: 15
      securityContext: {runAsNonRoot: true, runAsUser: 999, runAsGroup: 999}
      # Spread workers over nodes (and zones where there are several), so losing one node
      # loses as few workers as possible; ScheduleAnyway: never leave a worker pending for it.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
        - maxSkew: 1
          topologyKey: topology.kubernetes.io/zone
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
      containers:
        - name: worker
          image: tolgrasp:0.1.0
          # --insecure: plaintext inside the cluster network; see docs/operations.md "Security"
          # for --tls-cert/--tls-key/--tls-ca (mutual TLS with the coordinator).
          env:
            - name: TOLGRASP_THREADS
              valueFrom:
                resourceFieldRef: {containerName: worker, resource: requests.cpu, divisor: "1"}
          command:
            - tolgrasp-worker
            - --listen=0.0.0.0:50051
            - --insecure
            - --threads=$(TOLGRASP_THREADS)
            - --grace=5
          ports:
            - {name: grpc, containerPort: 50051}
          resources:
            requests: {cpu: "2", memory: 256Mi}
            limits: {cpu: "2", memory: 1Gi}
          securityContext: {allowPrivilegeEscalation: false, readOnlyRootFilesystem: true}
          lifecycle:
            preStop:
              exec: {command: ["sleep", "6"]}
          readinessProbe:
            grpc: {port: 50051}        # grpc.health.v1, served by every worker
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            failureThreshold: 3
---
apiVersion: v1
kind: Service
metadata:
  name: tolgrasp-worker
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
spec:
  clusterIP: None                  # headless: DNS returns the pod IPs themselves
  publishNotReadyAddresses: false  # only pods whose health probe passes
  selector: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
# At most one worker is evicted at a time by voluntary disruptions (node drains, cluster
# upgrades): a job loses at most one worker's shards at once, which it re-sends.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: tolgrasp-worker
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
