#!/usr/bin/env python3
"""Tests of deploy/k8s/check_manifests.py: the shipped manifests pass, and each of a list
of deliberately broken copies (made in a temporary directory: a probe on a port the
container does not expose, a selector that matches no pod, a Secret that is not there,
an unknown server flag, ...) fails with the problem named. Run by deploy/k8s/check.sh:

    python3 -B deploy/k8s/check_manifests_test.py
"""

import contextlib
import io
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import check_manifests  # noqa: E402

SERVER_MAIN = os.path.join(HERE, "..", "..", "server", "main.cc")


def run_check(*variants, server_main=SERVER_MAIN):
    """(exit code, output) of check_manifests.main on these directories."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = check_manifests.main(["--server-main", server_main, *variants])
    return code, out.getvalue()


class Broken(unittest.TestCase):
    """Each test copies a variant, breaks one thing and expects the check to name it."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="k8s-check-test.")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def copy(self, variant):
        target = os.path.join(self.tmp, variant)
        if not os.path.isdir(target):
            shutil.copytree(os.path.join(HERE, variant), target)
        return target

    def mutate(self, variant, name, change):
        """Loads VARIANT/NAME, lets change(docs) edit it in place, writes it back."""
        path = os.path.join(self.copy(variant), name)
        with open(path, encoding="utf-8") as f:
            docs = [d for d in yaml.load_all(f, Loader=check_manifests.StrictLoader) if d]
        change(docs)
        with open(path, "w", encoding="utf-8") as f:
            yaml.safe_dump_all(docs, f, sort_keys=False)
        return self.copy(variant)

    def edit(self, variant, name, old, new):
        """Replaces text in VARIANT/NAME (for breakage that YAML loading would hide)."""
        path = os.path.join(self.copy(variant), name)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        self.assertIn(old, text)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text.replace(old, new, 1))
        return self.copy(variant)

    def assertFails(self, variant_dir, *expected, server_main=SERVER_MAIN):
        code, out = run_check(variant_dir, server_main=server_main)
        self.assertEqual(code, 1, f"the check passed a broken manifest:\n{out}")
        for text in expected:
            self.assertIn(text, out, f"expected the problem {text!r} to be named:\n{out}")
        for line in out.splitlines():
            self.assertTrue(line.startswith(("FAIL: ", "ok: ", "check_manifests: ")), line)

    # ---- helpers for the Deployment ----------------------------------------------------
    @staticmethod
    def pod(docs):
        return docs[0]["spec"]["template"]["spec"]

    @classmethod
    def server(cls, docs):
        return cls.pod(docs)["containers"][0]

    @classmethod
    def set_arg(cls, docs, flag, value):
        args = cls.server(docs)["args"]
        args[args.index(flag) + 1] = value

    # ---- the baseline: the copies themselves pass -------------------------------------
    def test_unchanged_copies_pass(self):
        # Loading and dumping again (what mutate() does) changes nothing the check sees,
        # so each failure below comes from its one change.
        for variant in ("replicated", "single"):
            for name in os.listdir(os.path.join(HERE, variant)):
                if name.endswith(".yaml"):
                    self.mutate(variant, name, lambda docs: None)
            code, out = run_check(self.copy(variant))
            self.assertEqual(code, 0, out)

    # ---- ports, probes, selectors -------------------------------------------------------
    def test_probe_on_a_port_the_container_does_not_expose(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)
                        ["readinessProbe"]["grpc"].update(port=50052))
        self.assertFails(d, "readinessProbe.grpc.port: 50052 is not the container's port "
                            "named grpc")

    def test_probe_not_grpc(self):
        def change(docs):
            self.server(docs)["livenessProbe"] = {"tcpSocket": {"port": "grpc"},
                                                  "periodSeconds": 20}
        self.assertFails(self.mutate("single", "deployment.yaml", change),
                         "livenessProbe: tcpSocket: use the native gRPC probe")

    def test_liveness_probe_missing(self):
        d = self.mutate("single", "deployment.yaml",
                        lambda docs: self.server(docs).pop("livenessProbe"))
        self.assertFails(d, "livenessProbe: missing")

    def test_liveness_probe_on_the_overall_status(self):
        # Readiness drops while the database is down; a liveness probe on it would restart
        # every replica then.
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)
                        ["livenessProbe"]["grpc"].pop("service"))
        self.assertFails(d, "livenessProbe.grpc.service: '': must be 'liveness'")

    def test_readiness_probe_on_liveness(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.server(docs)
                        ["readinessProbe"]["grpc"].update(service="liveness"))
        self.assertFails(d, "readinessProbe.grpc.service: 'liveness': leave service out")

    def test_selector_does_not_match_the_pod_labels(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: docs[0]["spec"]["selector"]
                        ["matchLabels"].update({"app.kubernetes.io/component": "serve"}))
        self.assertFails(d, "spec.selector.matchLabels.app.kubernetes.io/component: 'serve' "
                            "does not match the pod template's label")

    def test_service_selecting_no_pod(self):
        d = self.mutate("replicated", "service.yaml", lambda docs: docs[0]["spec"]["selector"]
                        .update({"app.kubernetes.io/name": "silhouete"}))
        self.assertFails(d, "Service/silhouette: spec.selector:", "selects no Deployment's pods",
                         "no headless Service (clusterIP: None) exposes the gRPC port")

    def test_service_target_port_missing_on_the_container(self):
        d = self.mutate("replicated", "service.yaml",
                        lambda docs: docs[0]["spec"]["ports"][0].update(targetPort="grcp"))
        self.assertFails(d, "spec.ports[0].targetPort: 'grcp' is no container port")

    def test_service_not_headless_with_replicas(self):
        d = self.mutate("replicated", "service.yaml", lambda docs: docs[0]["spec"].pop("clusterIP"))
        self.assertFails(d, "3 replicas but no headless Service")

    def test_listen_port_differs_from_the_grpc_port(self):
        d = self.mutate("replicated", "deployment.yaml",
                        lambda docs: self.set_arg(docs, "--listen", "0.0.0.0:50052"))
        self.assertFails(d, "--listen 0.0.0.0:50052: not the port named grpc (50051)")

    def test_listen_on_loopback(self):
        d = self.mutate("single", "deployment.yaml",
                        lambda docs: self.set_arg(docs, "--listen", "127.0.0.1:50051"))
        self.assertFails(d, "--listen 127.0.0.1:50051: listen on 0.0.0.0")

    # ---- references ---------------------------------------------------------------------
    def test_secret_volume_names_a_missing_secret(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.pod(docs)["volumes"][0]
                        ["secret"].update(secretName="silhouette-token"))
        self.assertFails(d, "Secret 'silhouette-token' is defined nowhere in this variant")

    def test_secret_key_missing(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)["env"][0]
                        ["valueFrom"]["secretKeyRef"].update(key="uri"))
        self.assertFails(d, "Secret silhouette-postgres has no key 'uri'")

    def test_claim_missing(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.pod(docs)["volumes"][0]
                        ["persistentVolumeClaim"].update(claimName="silhouette-db"))
        self.assertFails(d, "no PersistentVolumeClaim 'silhouette-db' in this variant")

    def test_undefined_variable_in_args(self):
        d = self.mutate("replicated", "deployment.yaml",
                        lambda docs: self.set_arg(docs, "--store", "$(SILHOUETTE_STOR)"))
        self.assertFails(d, "$(SILHOUETTE_STOR) refers to no variable")

    def test_tokens_file_not_in_the_secret_volume(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.set_arg(
            docs, "--tokens-file", "/etc/silhouette/tokens/token"))
        self.assertFails(d, "has no file 'token'")

    # ---- the server's command line ------------------------------------------------------
    def test_unknown_server_flag(self):
        def change(docs):
            args = self.server(docs)["args"]
            args[args.index("--metrics-listen")] = "--metrics-port"
        self.assertFails(self.mutate("replicated", "deployment.yaml", change),
                         "unknown flag --metrics-port", "did you mean --metrics-listen")

    def test_flags_come_from_server_main_cc(self):
        # A server/main.cc without --metrics-listen: the unchanged manifests now fail.
        with open(SERVER_MAIN, encoding="utf-8") as f:
            text = f.read()
        self.assertIn('"--metrics-listen"', text)
        fake = os.path.join(self.tmp, "main.cc")
        with open(fake, "w", encoding="utf-8") as f:
            f.write(text.replace('"--metrics-listen"', '"--prometheus-listen"'))
        self.assertFails(self.copy("single"), "unknown flag --metrics-listen", server_main=fake)

    def test_flag_given_twice(self):
        d = self.mutate("replicated", "deployment.yaml",
                        lambda docs: self.server(docs)["args"].extend(["--threads", "4"]))
        self.assertFails(d, "--threads given twice")

    def test_entrypoint_not_replaced(self):
        d = self.mutate("replicated", "deployment.yaml",
                        lambda docs: self.server(docs).pop("command"))
        self.assertFails(d, "command: missing: the image's ENTRYPOINT already passes")

    def test_no_tokens_file(self):
        def change(docs):
            args = self.server(docs)["args"]
            i = args.index("--tokens-file")
            del args[i:i + 2]
        self.assertFails(self.mutate("single", "deployment.yaml", change),
                         "no --tokens-file: the server then admits every call")

    def test_connection_string_in_the_manifest(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.set_arg(
            docs, "--store", "postgresql://silhouette:secret@db:5432/silhouette"))
        self.assertFails(d, "--store with a literal connection string")

    def test_tls_with_grpc_probes(self):
        def change(docs):
            self.server(docs)["args"] += ["--tls-cert", "/etc/silhouette/tokens/tls.crt",
                                          "--tls-key", "/etc/silhouette/tokens/tls.key"]
        self.assertFails(self.mutate("single", "deployment.yaml", change),
                         "the kubelet's gRPC probe cannot speak")

    def test_documented_tls_change_passes(self):
        # The TLS edit deploy/README.md describes: the Secret silhouette-tls mounted, the
        # two flags, and exec probes with the image's client instead of grpc probes.
        def change(docs):
            pod, server = self.pod(docs), self.server(docs)
            pod["volumes"].append({"name": "tls", "secret": {"secretName": "silhouette-tls",
                                                             "defaultMode": 0o440}})
            server["volumeMounts"].append({"name": "tls", "mountPath": "/etc/silhouette/tls",
                                           "readOnly": True})
            server["args"] += ["--tls-cert", "/etc/silhouette/tls/tls.crt",
                               "--tls-key", "/etc/silhouette/tls/tls.key"]
            for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
                del server[probe]["grpc"]
                server[probe]["exec"] = {"command": [
                    "/usr/local/bin/silhouette", "--server", "localhost:50051", "--tls-ca",
                    "/etc/silhouette/tls/ca.crt", "--timeout", "3", "health"] +
                    (["--service", "liveness"] if probe == "livenessProbe" else [])}
        for variant in ("replicated", "single"):
            code, out = run_check(self.mutate(variant, "deployment.yaml", change))
            self.assertEqual(code, 0, out)

    # ---- SQLite: one replica, Recreate --------------------------------------------------
    def test_sqlite_rolling_update(self):
        d = self.mutate("single", "deployment.yaml",
                        lambda docs: docs[0]["spec"].update(strategy={"type": "RollingUpdate"}))
        self.assertFails(d, "spec.strategy.type: a SQLite store: must be Recreate")

    def test_sqlite_two_replicas(self):
        d = self.mutate("single", "deployment.yaml",
                        lambda docs: docs[0]["spec"].update(replicas=2))
        self.assertFails(d, "spec.replicas: 2: a SQLite store may be opened by one server only")

    def test_sqlite_store_not_on_the_claim(self):
        d = self.mutate("single", "deployment.yaml",
                        lambda docs: self.set_arg(docs, "--store", "/tmp/silhouette.db"))
        self.assertFails(d, "the SQLite file must be on a mounted PersistentVolumeClaim")

    # ---- resources, security ------------------------------------------------------------
    def test_request_above_limit(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)
                        ["resources"]["requests"].update(memory="2Gi"))
        self.assertFails(d, "resources.requests.memory: '2Gi' is more than the limit '1Gi'")

    def test_bad_quantity(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.server(docs)
                        ["resources"]["limits"].update(cpu="2 cores"))
        self.assertFails(d, "'2 cores' is not a resource quantity")

    def test_writable_root_file_system(self):
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)
                        ["securityContext"].update(readOnlyRootFilesystem=False))
        self.assertFails(d, "readOnlyRootFilesystem: must be true")

    def test_capabilities_kept(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.server(docs)
                        ["securityContext"]["capabilities"].update(drop=[]))
        self.assertFails(d, "capabilities.drop: must contain ALL")

    def test_root(self):
        d = self.mutate("single", "deployment.yaml", lambda docs: self.pod(docs)
                        ["securityContext"].update(runAsNonRoot=False))
        self.assertFails(d, "runAsNonRoot must be true")

    # ---- PodDisruptionBudget ------------------------------------------------------------
    def test_pdb_blocking_every_eviction(self):
        def change(docs):
            docs[0]["spec"].pop("maxUnavailable")
            docs[0]["spec"]["minAvailable"] = 3
        self.assertFails(self.mutate("replicated", "pdb.yaml", change),
                         "allows no eviction: node drains would hang")

    def test_pdb_missing(self):
        d = self.copy("replicated")
        os.remove(os.path.join(d, "pdb.yaml"))
        self.assertFails(d, "3 replicas but no PodDisruptionBudget selects them")

    # ---- schema and YAML ----------------------------------------------------------------
    def test_misspelt_field(self):
        d = self.edit("replicated", "deployment.yaml", "readinessProbe:", "readinesProbe:")
        self.assertFails(d, "containers[0].readinesProbe: unknown field of Container",
                         "readinessProbe: missing")

    def test_annotation_that_is_a_number(self):
        d = self.edit("single", "service.yaml", 'prometheus.io/port: "9090"',
                      "prometheus.io/port: 9090")
        self.assertFails(d, "metadata.annotations.prometheus.io/port: must be a string")

    def test_metrics_annotation_on_another_port(self):
        d = self.edit("replicated", "deployment.yaml", 'prometheus.io/port: "9090"',
                      'prometheus.io/port: "9091"')
        self.assertFails(d, "'9091' is not the metrics port of Deployment/silhouette (9090)")

    def test_integer_field_given_as_text(self):
        d = self.edit("replicated", "deployment.yaml", "replicas: 3", 'replicas: "three"')
        self.assertFails(d, "spec.replicas: must be an integer")

    def test_duplicate_key(self):
        # PyYAML alone would keep the second value silently; kubectl refuses the file.
        d = self.edit("single", "pvc.yaml", "  accessModes:",
                      "  volumeMode: Filesystem\n  volumeMode: Block\n  accessModes:")
        self.assertFails(d, "pvc.yaml: not valid YAML", "duplicate key 'volumeMode'")

    def test_not_yaml(self):
        d = self.edit("single", "service.yaml", "  type: ClusterIP",
                      "  type: ClusterIP\n   - broken: [")
        self.assertFails(d, "service.yaml: not valid YAML")

    def test_unknown_kind(self):
        def change(docs):
            docs[0]["apiVersion"] = "apps/v1"
            docs[0]["kind"] = "StatefulSet"
        self.assertFails(self.mutate("single", "deployment.yaml", change),
                         "kind: 'StatefulSet': not a kind these manifests use")

    def test_namespace_hard_coded(self):
        d = self.mutate("single", "pvc.yaml",
                        lambda docs: docs[0]["metadata"].update(namespace="robots"))
        self.assertFails(d, "metadata.namespace: set: leave it out")

    # ---- Secrets ------------------------------------------------------------------------
    def test_secret_among_the_applied_manifests(self):
        d = self.copy("single")
        shutil.copy(os.path.join(d, "secrets-example", "tokens.yaml"),
                    os.path.join(d, "tokens.yaml"))
        self.assertFails(d, "a Secret among the applied manifests", "defined twice")

    def test_real_value_in_a_placeholder(self):
        d = self.edit("replicated", os.path.join("secrets-example", "postgres.yaml"),
                      "silhouette:CHANGE-ME@", "silhouette:hunter2@")
        self.assertFails(d, "stringData.url: not a placeholder")

    # ---- the command line of the script -------------------------------------------------
    def test_exit_codes_of_the_script(self):
        script = os.path.join(HERE, "check_manifests.py")
        good = subprocess.run([sys.executable, "-B", script, os.path.join(HERE, "replicated"),
                               os.path.join(HERE, "single")], capture_output=True, text=True)
        self.assertEqual(good.returncode, 0, good.stdout + good.stderr)
        d = self.mutate("replicated", "deployment.yaml", lambda docs: self.server(docs)
                        ["startupProbe"]["grpc"].update(port=9090))
        bad = subprocess.run([sys.executable, "-B", script, d], capture_output=True, text=True)
        self.assertEqual(bad.returncode, 1, bad.stdout + bad.stderr)
        self.assertIn("startupProbe.grpc.port: 9090 is not the container's port named grpc",
                      bad.stdout)


class Quantities(unittest.TestCase):
    def test_parse(self):
        q = check_manifests.parse_quantity
        self.assertEqual(q("500m"), q("0.5"))
        self.assertEqual(q("1Gi"), 2**30)
        self.assertEqual(q("1G"), 10**9)
        self.assertEqual(q(2), 2)
        self.assertEqual(q("1e3"), 1000)
        self.assertLess(q("512Mi"), q("1Gi"))
        for bad in ("1 Gi", "1GB", "", "Gi", True, None, [1]):
            self.assertIsNone(q(bad), bad)


if __name__ == "__main__":
    unittest.main(verbosity=1)
