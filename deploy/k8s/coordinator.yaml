# Coordinator: one replica with its SQLite database on a PersistentVolumeClaim. Validated by
# deploy/test/k8s-validate.sh (ctest -L k8s) against the Kubernetes API schema.
# Exactly one coordinator may use a database (it is opened with an exclusive lock), hence
# replicas: 1 and the Recreate strategy (the old pod releases the volume before the new one
# starts). A restarted pod resumes every unfinished job from the database.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tolgrasp-coordinator-data
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 1Gi}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: tolgrasp-coordinator
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: coordinator}
spec:
  replicas: 1
  strategy: {type: Recreate}
  selector:
    matchLabels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: coordinator}
  template:
    metadata:
      labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: coordinator}
    spec:
      terminationGracePeriodSeconds: 15
      # The image's user tolgrasp (uid/gid 999); fsGroup makes the volume writable by it.
      securityContext: {runAsNonRoot: true, runAsUser: 999, runAsGroup: 999, fsGroup: 999}
      containers:
        - name: coordinator
          image: tolgrasp:0.1.0
          env:
            - name: POD_NAMESPACE
              valueFrom: {fieldRef: {fieldPath: metadata.namespace}}
          command:
            - tolgrasp-coordinator
            - --listen=0.0.0.0:50050
            - --insecure  # plaintext; see docs/operations.md "Security" for TLS and --tokens
            - --workers=dns:///tolgrasp-worker.$(POD_NAMESPACE).svc.cluster.local:50051
            - --db=/var/lib/tolgrasp/data/coordinator.db
            - --resolve-interval=5
            - --rpc-timeout=300
          ports:
            - {name: grpc, containerPort: 50050}
          volumeMounts:
            - {name: data, mountPath: /var/lib/tolgrasp/data}
          securityContext: {allowPrivilegeEscalation: false}
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {memory: 2Gi}
          readinessProbe:
            grpc: {port: 50050}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50050}
            periodSeconds: 10
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: tolgrasp-coordinator-data}
---
apiVersion: v1
kind: Service
metadata:
  name: tolgrasp-coordinator
  labels: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: coordinator}
spec:
  selector: {app.kubernetes.io/name: tolgrasp, app.kubernetes.io/component: coordinator}
  ports:
    - {name: grpc, port: 50050, targetPort: grpc}
