# Workers: a Deployment of stateless pods behind a HEADLESS Service. UNTESTED.
# The coordinator is given --workers dns:///tolgrasp-worker.<namespace>.svc.cluster.local:50051;
# a headless Service (clusterIP: None) makes that name resolve to every ready pod's IP, and the
# coordinator re-resolves it periodically, so scaling the Deployment adds/removes workers.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: tolgrasp-worker
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
spec:
  replicas: 4
  selector:
    matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: worker}
    spec:
      terminationGracePeriodSeconds: 10
      containers:
        - name: worker
          image: tolgrasp:0.1.0
          # --threads defaults to the cores the process sees; pin it to the CPU request so
          # the coordinator's in-flight limit (from Info) matches what the pod may use.
          # --insecure: plaintext inside the cluster network; see docs/operations.md "Security"
          # for --tls-cert/--tls-key/--tls-ca (mutual TLS with the coordinator).
          command: ["tolgrasp-worker", "--listen", "0.0.0.0:50051", "--insecure", "--threads", "2"]
          ports:
            - {name: grpc, containerPort: 50051}
          resources:
            requests: {cpu: "2", memory: 256Mi}
            limits: {cpu: "2", memory: 1Gi}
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
