# Optional: the shape of the Secret for serving TLS (deploy/README.md, "Kubernetes", TLS).
# The base manifests do not use it; a placeholder, never a real key. Create the real one
# by hand:
#
#   kubectl -n NS create secret generic silhouette-tls \
#       --from-file=tls.crt=server.crt --from-file=tls.key=server.key --from-file=ca.crt=ca.crt
#
# tls.crt: the server's certificate chain (its names: silhouette.NS.svc.cluster.local,
# which clients dial, and localhost, which the exec probes dial); tls.key: its key;
# ca.crt: the CA that signed it (for the probes' client).
apiVersion: v1
kind: Secret
metadata:
  name: silhouette-tls
type: Opaque
stringData:
  tls.crt: CHANGE-ME
  tls.key: CHANGE-ME
  ca.crt: CHANGE-ME
