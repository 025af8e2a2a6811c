# Redis for the replicas' work leases and the index of the shared cache (--redis redis:6379).
# Coordination only, nothing to keep: no persistence, and a restart costs at most some
# horizons computed twice (leases and index start empty; the cache volume is untouched).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: redis
  labels:
    app.kubernetes.io/name: terralux-redis
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: terralux-redis
  template:
    metadata:
      labels:
        app.kubernetes.io/name: terralux-redis
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 999   # the image's redis user
        fsGroup: 999
      containers:
        - name: redis
          image: redis:7
          args: ["--save", "", "--appendonly", "no", "--maxmemory", "256mb",
                 "--maxmemory-policy", "volatile-lru"]
          ports:
            - name: redis
              containerPort: 6379
          readinessProbe:
            exec:
              command: ["redis-cli", "ping"]
            periodSeconds: 5
          livenessProbe:
            tcpSocket:
              port: 6379
            initialDelaySeconds: 5
            periodSeconds: 10
          resources:
            requests:
              cpu: 100m
              memory: 128Mi
            limits:
              cpu: "1"
              memory: 384Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          emptyDir: {}
---
apiVersion: v1
kind: Service
metadata:
  name: redis
  labels:
    app.kubernetes.io/name: terralux-redis
spec:
  selector:
    app.kubernetes.io/name: terralux-redis
  ports:
    - name: redis
      port: 6379
      targetPort: redis
