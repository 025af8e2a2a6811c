# terralux-server replicas: stateless (terrains read-only, horizons in a shared disk cache,
# work shared through Redis),
# health from the gRPC health service, bounded CPU and memory.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: terralux
  labels:
    app.kubernetes.io/name: terralux
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: terralux
  template:
    metadata:
      labels:
        app.kubernetes.io/name: terralux
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: terralux-server
          image: terralux:latest
          # The image's entrypoint adds --cache-dir /cache; --redis makes the replicas compute
          # each cold tile once between them (redis.yaml).
          args: ["--terrain", "alps=/terrains/N46E008.tif", "--cache-mb", "1024",
                 "--workers", "2", "--redis", "redis:6379"]
          ports:
            - name: grpc
              containerPort: 50051
          readinessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 2
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 10
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
          volumeMounts:
            - name: terrains
              mountPath: /terrains
              readOnly: true
            - name: cache
              mountPath: /cache
            - name: tmp
              mountPath: /tmp
      terminationGracePeriodSeconds: 15   # the server gives streams 8 s after SIGTERM
      volumes:
        - name: terrains
          persistentVolumeClaim:
            claimName: terralux-terrains
            readOnly: true
        - name: cache
          persistentVolumeClaim:
            claimName: terralux-cache
        - name: tmp
          emptyDir: {}
