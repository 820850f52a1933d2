# The SQLite model store (/var/lib/silhouette/silhouette.db and its -wal/-shm files).
# ReadWriteOnce on a block-backed storage class (the cluster's default when
# storageClassName is left out): SQLite's locking and WAL need a local file system, not
# NFS. Size: the demo store, 40 training scans of one class, is 3 MB plus a 4 MB WAL
# (measured 2026-12-13); BackupStore stages a full copy beside the store, so keep more
# than twice the store free. 5Gi leaves room for hundreds of classes.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: silhouette-data
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 5Gi
