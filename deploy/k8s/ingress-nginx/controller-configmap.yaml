# Settings of the ingress-nginx controller itself (they apply to every Ingress it serves, so they
# are not part of this kustomization): merge these keys into the controller's ConfigMap, e.g.
#   kubectl -n ingress-nginx patch configmap ingress-nginx-controller --type merge \
#     --patch-file deploy/k8s/ingress-nginx/controller-configmap.yaml
# or the Helm chart's `controller.config`. They are the client-side limits of
# deploy/nginx/nginx.conf. nginx's send_timeout (20 s there) has no key here: the controller
# keeps nginx's 60 s, and a pod's own ROTATION_SEND_TIMEOUT bounds what it holds for the proxy.
apiVersion: v1
kind: ConfigMap
metadata:
  name: ingress-nginx-controller
  namespace: ingress-nginx
data:
  # the whole request header within 5 s: idle and trickling connections are closed
  client-header-timeout: "5"
  # at most 10 s between two reads of a request body
  client-body-timeout: "10"
  # idle keep-alive connections from clients
  keep-alive: "15"
  # request line and each header line within 16 KB (414 / 400 beyond)
  client-header-buffer-size: "4k"
  large-client-header-buffers: "4 16k"
  max-worker-connections: "8192"
  # under the pods' ROTATION_KEEP_ALIVE_TIMEOUT (75 s): the proxy closes idle ones first
  upstream-keepalive-timeout: "60"
