# One replica: an ordinary ClusterIP Service for both ports. Clients use
# silhouette.NS.svc.cluster.local:50051 (or dns:///silhouette.NS.svc.cluster.local:50051,
# the same target the replicated variant needs).
apiVersion: v1
kind: Service
metadata:
  name: silhouette
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
  annotations:
    # Metrics (/metrics, plain HTTP, no token), for a Prometheus that discovers Services
    # by annotation, or a ServiceMonitor selecting port `metrics`.
    prometheus.io/scrape: "true"
    prometheus.io/port: "9090"
    prometheus.io/path: /metrics
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9090
      targetPort: metrics
      protocol: TCP
