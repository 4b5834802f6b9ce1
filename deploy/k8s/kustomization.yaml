# kubectl apply -k deploy/k8s   (rendered and validated by deploy/test/k8s-validate.sh)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - worker.yaml
  - coordinator.yaml
