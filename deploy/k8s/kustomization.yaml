# kubectl apply -k deploy/k8s   (UNTESTED)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - worker.yaml
  - coordinator.yaml
