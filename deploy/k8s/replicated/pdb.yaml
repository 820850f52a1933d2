# Voluntary disruptions (node drains, cluster upgrades) evict at most one replica at a
# time; with maxUnavailable (not minAvailable) a drain never hangs, whatever the replica
# count.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: silhouette
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: silhouette
      app.kubernetes.io/component: server
