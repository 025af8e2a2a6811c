# More replicas when lighting keeps the CPUs busy.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: terralux
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: terralux
  minReplicas: 3
  maxReplicas: 12
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
