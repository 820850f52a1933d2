# silhouette-server, one replica with its SQLite model store on a PersistentVolumeClaim.
#
#   kubectl -n NS apply -f deploy/k8s/single/          (after creating the Secret
#                                                        silhouette-tokens: deploy/README.md)
#
# One replica only, and strategy Recreate: the SQLite file must never be opened by two
# pods at once (a rolling update would start the new pod while the old one still has
# it open, and a ReadWriteOnce volume may not even attach to a second node). An update
# therefore stops the server before starting the new one: seconds without service.
# Needs Kubernetes >= 1.24 (the kubelet's native gRPC probes are on by default from 1.24).
# deploy/k8s/check.sh validates this file offline.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: silhouette
  labels:
    app.kubernetes.io/name: silhouette
    app.kubernetes.io/component: server
spec:
  replicas: 1
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: silhouette
      app.kubernetes.io/component: server
  strategy:
    type: Recreate
  template:
    metadata:
      labels:
        app.kubernetes.io/name: silhouette
        app.kubernetes.io/component: server
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # The server never talks to the Kubernetes API, and service links would only add
      # SILHOUETTE_* variables to its environment.
      automountServiceAccountToken: false
      enableServiceLinks: false
      # On SIGTERM the server drains running calls for up to 5 s and closes the store
      # (server/main.cc); it receives SIGTERM as PID 1 too, so no init is needed.
      terminationGracePeriodSeconds: 30
      securityContext:
        # uid/gid 10001: the user `silhouette` of deploy/Containerfile.
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # Makes the new volume writable by that user, and is the group of the mounted
        # Secret files (defaultMode 0440 below).
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          # Built by deploy/container-check.sh (or `podman build -f deploy/Containerfile`);
          # retag and push it to a registry the cluster pulls from and put that name here
          # (deploy/README.md, "Kubernetes"). IfNotPresent: with the tag `latest`
          # Kubernetes would otherwise always pull.
          image: localhost/silhouette:latest
          imagePullPolicy: IfNotPresent
          # The image's ENTRYPOINT already passes --listen and --store, and the server
          # refuses an option given twice: replace the entrypoint, give every flag here.
          command: ["/usr/local/bin/silhouette-server"]
          args:
            - --listen
            - 0.0.0.0:50051
            # On the volume (pvc.yaml); the first start creates it and imports the shipped person model
            # `person` (4.0 s, docs/BENCHMARKS.md "Training"). Backups are staged beside it.
            - --store
            - /var/lib/silhouette/silhouette.db
            # Without --tokens-file the server admits every call and so listens on
            # loopback only, where neither clients nor the kubelet's probes reach it.
            - --tokens-file
            - /etc/silhouette/tokens/tokens
            - --metrics-listen
            - 0.0.0.0:9090
            # As many request threads as the CPU limit below.
            - --threads
            - "2"
            # Calls served at once (default 64); the memory limit below is sized for 16.
            - --max-concurrent-requests
            - "16"
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9090
              protocol: TCP
          # grpc.health.v1.Health/Check with the empty service name (no token needed). The
          # server serves only after opening (and migrating) the store and seeding.
          startupProbe:
            grpc:
              port: 50051
            # Up to 36 x 5 s = 180 s (deploy/container-check.sh's health timeout).
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 36
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
              # Whether the process answers: SERVING while readiness is not (a replica
              # waiting for its database is kept out of traffic, not restarted).
              service: liveness
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          # The same sizing as deploy/k8s/replicated/deployment.yaml, where each figure's
          # source is given: CPU from docs/BENCHMARKS.md "RecognizeScan over loopback"
          # (1 client 77 scans/s: request 1 core; 2 clients 120 and 4 clients 132 scans/s
          # with --threads 2 on 2 vCPUs: limit 2 cores), memory from the peak RSS measured
          # with the same load (379 MiB with 16 calls in flight, 420 MiB with 32: request
          # 512Mi, limit 1Gi).
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            privileged: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/silhouette
            - name: tokens
              mountPath: /etc/silhouette/tokens
              readOnly: true
            # SQLite's temporary files; the root file system is read-only.
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: silhouette-data
        - name: tokens
          secret:
            secretName: silhouette-tokens
            defaultMode: 0440
            items:
              - key: tokens
                path: tokens
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
