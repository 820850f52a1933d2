# The gRPC port as a headless Service, and the Prometheus metrics port.
#
# Headless (clusterIP: None): the cluster DNS answers silhouette.NS.svc.cluster.local
# with the address of every ready replica (readiness probe passing), instead of one
# virtual IP that would pin each long-lived gRPC connection, and so all of a client's
# calls, to one replica. A gRPC client with the target
# dns:///silhouette.NS.svc.cluster.local:50051 and the round_robin load-balancing policy
# (the silhouette CLI always uses round_robin) spreads its calls over all of them.
apiVersion: v1
kind: Service
metadata:
  name: silhouette
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
---
# Metrics (/metrics, plain HTTP, no token): for a Prometheus that discovers Services by
# annotation, or a ServiceMonitor selecting this Service's labels and port `metrics`.
apiVersion: v1
kind: Service
metadata:
  name: silhouette-metrics
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: metrics
  annotations:
    prometheus.io/scrape: "true"
    prometheus.io/port: "9090"
    prometheus.io/path: /metrics
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
  ports:
    - name: metrics
      port: 9090
      targetPort: metrics
      protocol: TCP
