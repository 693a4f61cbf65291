# Kustomize base for the rotation service:  kubectl apply -k deploy/k8s  (or kustomize build).
# Set your registry and tag with:  kustomize edit set image rotation-service=REGISTRY/rotation-service:TAG
# and the namespace with `namespace:` here, or in an overlay that lists this folder as a resource.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
  - ingress.yaml
images:
  - name: rotation-service
    newTag: "0.1.0"
