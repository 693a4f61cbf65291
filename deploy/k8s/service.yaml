# ClusterIP in front of the replicas. kube-proxy balances connections, not requests: clients that
# hold a few keep-alive connections open stick to a few pods until ROTATION_CONNECTION_MAX_AGE
# closes them; an L7 proxy (ingress, service mesh) balances each request.
apiVersion: v1
kind: Service
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: rotation-service
  ports:
    - name: http
      port: 80
      targetPort: http
