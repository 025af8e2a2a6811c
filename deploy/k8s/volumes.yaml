# Terrains: read by every replica. Cache: horizons shared by every replica (ReadWriteMany:
# NFS, CephFS, a cloud file store); entries are checksummed and renamed into place, so
# concurrent writers are safe.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: terralux-terrains
spec:
  accessModes: ["ReadOnlyMany"]
  resources:
    requests:
      storage: 50Gi
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: terralux-cache
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 100Gi
