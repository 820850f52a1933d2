# The shape of the Secret that deployment.yaml reads --store from; a placeholder, never
# real credentials. `kubectl apply -f deploy/k8s/replicated/` does not read this folder
# (no -R); create the real Secret by hand (deploy/README.md, "Kubernetes"):
#
#   kubectl -n NS create secret generic silhouette-postgres \
#       --from-literal=url='postgresql://USER:PASSWORD@HOST:5432/DB'
#
# deploy/k8s/check.sh checks that the name and key the Deployment refers to exist here.
apiVersion: v1
kind: Secret
metadata:
  name: silhouette-postgres
type: Opaque
stringData:
  url: postgresql://silhouette:CHANGE-ME@postgres:5432/silhouette
