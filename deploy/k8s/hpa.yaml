# Scale on CPU: the work is CPU-bound NumPy and JSON, one worker per pod with a 1-CPU request.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: rotation-service
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
