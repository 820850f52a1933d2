# silhouette-server, several replicas sharing one PostgreSQL model store.
#
#   kubectl -n NS apply -f deploy/k8s/replicated/      (after creating the two Secrets:
#                                                        deploy/README.md, "Kubernetes")
#
# Clients balance over the replicas themselves: the headless Service (service.yaml) gives
# one DNS A record per ready pod, and `silhouette --server
# dns:///silhouette.NS.svc.cluster.local:50051` connects to all of them round robin.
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
  # Scale with `kubectl -n NS scale deployment/silhouette --replicas=N`; the PDB
  # (pdb.yaml) lets one replica at a time be evicted.
  replicas: 3
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: silhouette
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      # Start a new replica before stopping an old one: capacity never drops in a rollout.
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: silhouette
        app.kubernetes.io/component: server
      annotations:
        # For a Prometheus that discovers pods by annotation (service.yaml has a Service
        # for the metrics port too).
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # The server never talks to the Kubernetes API, and service links would only add
      # SILHOUETTE_* variables to its environment.
      automountServiceAccountToken: false
      enableServiceLinks: false
      # On SIGTERM the server drains running calls for up to 5 s (server/main.cc). It
      # receives SIGTERM as PID 1 too (it blocks the signal and sigwait()s for it; checked
      # with the image run without --init), so no init process is needed in the pod.
      terminationGracePeriodSeconds: 30
      securityContext:
        # uid/gid 10001: the user `silhouette` of deploy/Containerfile.
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # Group of the mounted Secret files (defaultMode 0440 below).
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        # Replicas on different nodes where there are enough; never blocks scheduling.
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: silhouette
              app.kubernetes.io/component: server
      containers:
        - name: server
          # Built by deploy/container-check.sh (or `podman build -f deploy/Containerfile`).
          # A cluster pulls it from a registry: retag and push it there and put that name
          # here (deploy/README.md, "Kubernetes"). IfNotPresent: with the tag `latest`
          # Kubernetes would otherwise always pull, which fails for an image that exists
          # only on the node.
          image: localhost/silhouette:latest
          imagePullPolicy: IfNotPresent
          # The image's ENTRYPOINT already passes --listen and --store, and the server
          # refuses an option given twice ("--store: At Most 1 required but received 2"):
          # replace the entrypoint, and give every flag here.
          command: ["/usr/local/bin/silhouette-server"]
          args:
            - --listen
            - 0.0.0.0:50051
            # The PostgreSQL connection string, from the Secret silhouette-postgres.
            - --store
            - $(SILHOUETTE_STORE)
            # Without --tokens-file the server admits every call and so listens on
            # loopback only, where neither clients nor the kubelet's probes reach it.
            - --tokens-file
            - /etc/silhouette/tokens/tokens
            - --metrics-listen
            - 0.0.0.0:9090
            # As many request threads as the CPU limit below (0 would mean one per core of
            # the node, which the limit does not let the pod use).
            - --threads
            - "2"
            # Calls served at once (default 64); the memory limit below is sized for 16.
            # One more gets RESOURCE_EXHAUSTED at once, which a client may retry on another
            # replica.
            - --max-concurrent-requests
            - "16"
            # A shared store is seeded (or restored from a backup) once, not by every
            # replica racing on an empty database.
            - --no-seed-class
          env:
            - name: SILHOUETTE_STORE
              valueFrom:
                secretKeyRef:
                  name: silhouette-postgres
                  key: url
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9090
              protocol: TCP
          # grpc.health.v1.Health/Check with the empty service name: the server's overall
          # status, its readiness (server/grpc/readiness.h: SERVING once the models are warmed
          # up and while the store can be read), which needs no token.
          startupProbe:
            grpc:
              port: 50051
            # Up to 36 x 5 s = 180 s to serve (deploy/container-check.sh's health timeout);
            # liveness starts counting only after that.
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
          resources:
            # CPU, from docs/BENCHMARKS.md "RecognizeScan over loopback" (silhouette-load
            # against silhouette-server --threads 2 on the 2-vCPU machine):
            # - request 1 core: one client's back-to-back requests (p50 12.6 ms, 77 scans/s)
            #   keep about one of the two cores busy;
            # - limit 2 cores: 2 concurrent clients reach 120 scans/s and 4 only 132 scans/s,
            #   so a replica with --threads 2 is saturated at 2 cores.
            # Memory: measured on the same machine with the same silhouette-load run (2.17
            # MB scans, three trained classes), 2026-12-22, server on jemalloc, its peak
            # RSS (VmHWM): 140 MiB with 1 concurrent client, 163 MiB with 2, 322 MiB with
            # 8, 379 MiB with 16, 420 MiB with 32; the 10-minute soak of
            # docs/BENCHMARKS.md (4 clients, trainings alongside) peaked at 282 MiB. Hence
            # - request 512Mi: above the peak at 16 and 32 calls in flight;
            # - limit 1Gi: twice that, for larger scans (memory grows with the scan) and
            #   training alongside.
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
            - name: tokens
              mountPath: /etc/silhouette/tokens
              readOnly: true
            # The only writable directory, for temporary files.
            - name: tmp
              mountPath: /tmp
      volumes:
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
