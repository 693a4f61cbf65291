# One uvicorn worker per pod, scaled by replicas (hpa.yaml): the Service and the HPA then see
# every CPU's load, instead of one worker per pod holding every keep-alive connection.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  # No `replicas`: hpa.yaml owns the count (at least 2), and re-applying this file would reset it.
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: rotation-service
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rotation-service
    spec:
      automountServiceAccountToken: false  # the service never talks to the API server
      # preStop sleep (5 s) + ROTATION_GRACEFUL_TIMEOUT (20 s) stays below this
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:  # replicas on different nodes where there are several
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: rotation-service
      containers:
        - name: rotation-service
          image: rotation-service
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8000
          env:
            - name: ROTATION_WORKERS
              value: "1"
            - name: ROTATION_GRACEFUL_TIMEOUT
              value: "20"
            # Longer than the idle timeout of a proxy in front (ingress-nginx upstream: 60 s), so
            # the proxy closes idle connections first; recycled every 5 minutes so that
            # long-lived clients spread over new replicas.
            - name: ROTATION_KEEP_ALIVE_TIMEOUT
              value: "75"
            - name: ROTATION_CONNECTION_MAX_AGE
              value: "300"
          resources:
            # A maximum-size request (1,000,000 points, a 60 MB body) peaks at ~520 MB resident;
            # idle a worker uses ~70 MB. Lower ROTATION_MAX_POINTS if you lower the memory limit.
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          readinessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            # Generous: a large request keeps the single worker busy for a second or two.
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            preStop:
              # Keep serving while the endpoint removal reaches every node's proxy, then SIGTERM.
              exec:
                command: ["sleep", "5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 16Mi
