# ingress-nginx in front of the Service, with the limits and retries of the compose stack's proxy
# (deploy/nginx/nginx.conf, which explains each). Per-Ingress settings are these annotations; the
# client-side timeouts and header sizes are the controller's, in its ConfigMap:
# ingress-nginx/controller-configmap.yaml beside this file.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
  annotations:
    # the service's own limit, ROTATION_MAX_BODY_BYTES (128 MiB)
    nginx.ingress.kubernetes.io/proxy-body-size: "128m"
    nginx.ingress.kubernetes.io/client-body-buffer-size: "1m"
    # a pod that is gone costs at most 1 s before the next is tried
    nginx.ingress.kubernetes.io/proxy-connect-timeout: "1"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "30"
    nginx.ingress.kubernetes.io/proxy-read-timeout: "60"
    # Every operation is a pure function of its request (no state, no side effects), so a
    # POST is safe to send again on another pod after a failed or reset connection.
    nginx.ingress.kubernetes.io/proxy-next-upstream: "error timeout non_idempotent"
    nginx.ingress.kubernetes.io/proxy-next-upstream-tries: "2"
    nginx.ingress.kubernetes.io/proxy-next-upstream-timeout: "30"
    # whole requests and answers buffered by the proxy, answers beyond memory in temporary files
    nginx.ingress.kubernetes.io/proxy-request-buffering: "on"
    nginx.ingress.kubernetes.io/proxy-buffering: "on"
    nginx.ingress.kubernetes.io/proxy-buffer-size: "16k"
    nginx.ingress.kubernetes.io/proxy-buffers-number: "16"
    nginx.ingress.kubernetes.io/proxy-max-temp-file-size: "1024m"
    nginx.ingress.kubernetes.io/proxy-http-version: "1.1"
spec:
  ingressClassName: nginx
  rules:
    - http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service:
                name: rotation-service
                port:
                  name: http
