# Headless: DNS returns every ready replica, so clients balance with gRPC's round_robin
# (target "dns:///terralux-headless:50051") instead of a connection-level proxy.
apiVersion: v1
kind: Service
metadata:
  name: terralux-headless
  labels:
    app.kubernetes.io/name: terralux
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: terralux
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
