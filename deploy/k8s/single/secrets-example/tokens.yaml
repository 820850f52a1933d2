# The shape of the Secret with the server's bearer tokens (--tokens-file): one
# `<token> <scope>[,<scope>]` per line, scopes recognize and admin, tokens of 16
# characters or more. A placeholder: `kubectl apply -f deploy/k8s/single/` does not
# read this folder, and were it applied anyway, the server would refuse to start on it
# (the token CHANGE-ME is too short). Create the real Secret by hand (deploy/README.md,
# "Kubernetes"):
#
#   kubectl -n NS create secret generic silhouette-tokens --from-file=tokens=./tokens
#
# deploy/k8s/check.sh checks that the name and key the Deployment refers to exist here.
apiVersion: v1
kind: Secret
metadata:
  name: silhouette-tokens
type: Opaque
stringData:
  tokens: |
    CHANGE-ME admin
