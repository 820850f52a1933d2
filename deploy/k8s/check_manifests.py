#!/usr/bin/env python3
"""Offline checks of the Kubernetes manifests in deploy/k8s/ (run by deploy/k8s/check.sh).

Why not kubectl: `kubectl apply --dry-run=client` (Debian 12's kubectl 1.20, with or
without --validate=false and a dummy kubeconfig) still asks an API server for its
resource list before it sends anything, and fails with "unable to recognize ...:
connection refused"; its schema validation also comes from the server. Nothing in
kubectl validates a manifest offline. So this script does, with the Python standard
library and python3-yaml only:

  * the YAML itself (no duplicate keys, every document a mapping);
  * every field against a schema of the Kubernetes objects used here (SCHEMA below:
    unknown fields, e.g. a misspelt `readinesProbe`, and wrong types, e.g. an
    annotation that is a number, are errors), kinds and apiVersions;
  * the consistency of each variant: selectors match pod labels, Service and probe
    ports exist on the containers, every Secret, PersistentVolumeClaim and ConfigMap
    referenced is defined in the variant (Secrets as placeholders in secrets-example/),
    resource requests <= limits, security settings, PodDisruptionBudgets that allow an
    eviction;
  * the server's command line against server/main.cc: only flags the server has, none
    twice, --listen on the gRPC port, --tokens-file present and mounted from a Secret,
    --store from a Secret (PostgreSQL) or on a PersistentVolumeClaim (SQLite, then one
    replica and strategy Recreate), probes grpc on the gRPC port.

Usage: check_manifests.py [--server-main server/main.cc] VARIANT_DIR...
A variant directory holds the files `kubectl apply -f DIR` reads (*.yaml, *.yml,
*.json at its top level) and, in DIR/secrets-example/, placeholder Secrets that show
the name and keys of the Secrets an operator creates by hand (never applied).
Prints one line per problem (FILE: KIND/NAME: FIELD: message) and exits 1 if any.
"""

import argparse
import glob
import math
import os
import re
import sys
from fractions import Fraction

import yaml

# ---- YAML ------------------------------------------------------------------------------


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate mapping keys (PyYAML keeps the last silently;
    kubectl's YAML parser refuses them)."""


def _construct_mapping(loader, node, deep=False):
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a mapping key that is not a scalar", key_node.start_mark)
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)

# ---- schema ----------------------------------------------------------------------------
# The fields of the Kubernetes (1.24 and later) objects these manifests use, by type name.
# A field spec is a type name, "[T]" (list of T), or one of:
#   str int bool  intstr (int or string)  quantity ("500m", "1Gi", 2)
#   strmap (string -> string)  quantitymap (string -> quantity)  any (not checked)
# A field Kubernetes has that is missing here is reported as unknown: add it.

SCHEMA = {
    "ObjectMeta": {"name": "str", "namespace": "str", "labels": "strmap",
                   "annotations": "strmap"},
    "LabelSelector": {"matchLabels": "strmap", "matchExpressions": "[LabelSelectorRequirement]"},
    "LabelSelectorRequirement": {"key": "str", "operator": "str", "values": "[str]"},
    # apps/v1 Deployment
    "Deployment": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta",
                   "spec": "DeploymentSpec"},
    "DeploymentSpec": {"replicas": "int", "selector": "LabelSelector",
                       "template": "PodTemplateSpec", "strategy": "DeploymentStrategy",
                       "minReadySeconds": "int", "revisionHistoryLimit": "int",
                       "progressDeadlineSeconds": "int", "paused": "bool"},
    "DeploymentStrategy": {"type": "str", "rollingUpdate": "RollingUpdateDeployment"},
    "RollingUpdateDeployment": {"maxSurge": "intstr", "maxUnavailable": "intstr"},
    "PodTemplateSpec": {"metadata": "ObjectMeta", "spec": "PodSpec"},
    "PodSpec": {
        "activeDeadlineSeconds": "int", "affinity": "any",
        "automountServiceAccountToken": "bool", "containers": "[Container]",
        "dnsConfig": "any", "dnsPolicy": "str", "enableServiceLinks": "bool",
        "hostAliases": "any", "hostIPC": "bool", "hostNetwork": "bool", "hostPID": "bool",
        "hostname": "str", "imagePullSecrets": "[LocalObjectReference]",
        "initContainers": "[Container]", "nodeName": "str", "nodeSelector": "strmap",
        "os": "any", "overhead": "quantitymap", "preemptionPolicy": "str", "priority": "int",
        "priorityClassName": "str", "readinessGates": "any", "restartPolicy": "str",
        "runtimeClassName": "str", "schedulerName": "str",
        "securityContext": "PodSecurityContext", "serviceAccountName": "str",
        "setHostnameAsFQDN": "bool", "shareProcessNamespace": "bool", "subdomain": "str",
        "terminationGracePeriodSeconds": "int", "tolerations": "[Toleration]",
        "topologySpreadConstraints": "[TopologySpreadConstraint]", "volumes": "[Volume]"},
    "LocalObjectReference": {"name": "str"},
    "Toleration": {"key": "str", "operator": "str", "value": "str", "effect": "str",
                   "tolerationSeconds": "int"},
    "TopologySpreadConstraint": {"maxSkew": "int", "topologyKey": "str",
                                 "whenUnsatisfiable": "str", "labelSelector": "LabelSelector",
                                 "minDomains": "int", "nodeAffinityPolicy": "str",
                                 "nodeTaintsPolicy": "str", "matchLabelKeys": "[str]"},
    "Container": {
        "name": "str", "image": "str", "imagePullPolicy": "str", "command": "[str]",
        "args": "[str]", "workingDir": "str", "ports": "[ContainerPort]", "env": "[EnvVar]",
        "envFrom": "[EnvFromSource]", "resources": "ResourceRequirements",
        "volumeMounts": "[VolumeMount]", "volumeDevices": "any", "livenessProbe": "Probe",
        "readinessProbe": "Probe", "startupProbe": "Probe", "lifecycle": "Lifecycle",
        "terminationMessagePath": "str", "terminationMessagePolicy": "str",
        "securityContext": "SecurityContext", "stdin": "bool", "stdinOnce": "bool",
        "tty": "bool"},
    "ContainerPort": {"name": "str", "containerPort": "int", "protocol": "str",
                      "hostPort": "int", "hostIP": "str"},
    "EnvVar": {"name": "str", "value": "str", "valueFrom": "EnvVarSource"},
    "EnvVarSource": {"secretKeyRef": "KeySelector", "configMapKeyRef": "KeySelector",
                     "fieldRef": "ObjectFieldSelector",
                     "resourceFieldRef": "ResourceFieldSelector"},
    "KeySelector": {"name": "str", "key": "str", "optional": "bool"},
    "ObjectFieldSelector": {"apiVersion": "str", "fieldPath": "str"},
    "ResourceFieldSelector": {"containerName": "str", "resource": "str", "divisor": "quantity"},
    "EnvFromSource": {"prefix": "str", "configMapRef": "OptionalReference",
                      "secretRef": "OptionalReference"},
    "OptionalReference": {"name": "str", "optional": "bool"},
    "ResourceRequirements": {"requests": "quantitymap", "limits": "quantitymap"},
    "Probe": {"exec": "ExecAction", "httpGet": "HTTPGetAction", "tcpSocket": "TCPSocketAction",
              "grpc": "GRPCAction", "initialDelaySeconds": "int", "timeoutSeconds": "int",
              "periodSeconds": "int", "successThreshold": "int", "failureThreshold": "int",
              "terminationGracePeriodSeconds": "int"},
    "GRPCAction": {"port": "int", "service": "str"},
    "ExecAction": {"command": "[str]"},
    "HTTPGetAction": {"path": "str", "port": "intstr", "host": "str", "scheme": "str",
                      "httpHeaders": "[HTTPHeader]"},
    "HTTPHeader": {"name": "str", "value": "str"},
    "TCPSocketAction": {"port": "intstr", "host": "str"},
    "Lifecycle": {"postStart": "LifecycleHandler", "preStop": "LifecycleHandler"},
    "LifecycleHandler": {"exec": "ExecAction", "httpGet": "HTTPGetAction",
                         "tcpSocket": "TCPSocketAction", "sleep": "SleepAction"},
    "SleepAction": {"seconds": "int"},
    "SecurityContext": {"allowPrivilegeEscalation": "bool", "capabilities": "Capabilities",
                        "privileged": "bool", "procMount": "str",
                        "readOnlyRootFilesystem": "bool", "runAsGroup": "int",
                        "runAsNonRoot": "bool", "runAsUser": "int", "seLinuxOptions": "any",
                        "seccompProfile": "SeccompProfile", "windowsOptions": "any"},
    "Capabilities": {"add": "[str]", "drop": "[str]"},
    "PodSecurityContext": {"fsGroup": "int", "fsGroupChangePolicy": "str", "runAsGroup": "int",
                           "runAsNonRoot": "bool", "runAsUser": "int", "seLinuxOptions": "any",
                           "seccompProfile": "SeccompProfile", "supplementalGroups": "[int]",
                           "sysctls": "[Sysctl]", "windowsOptions": "any"},
    "SeccompProfile": {"type": "str", "localhostProfile": "str"},
    "Sysctl": {"name": "str", "value": "str"},
    "VolumeMount": {"name": "str", "mountPath": "str", "readOnly": "bool", "subPath": "str",
                    "subPathExpr": "str", "mountPropagation": "str"},
    "Volume": {"name": "str", "secret": "SecretVolumeSource",
               "configMap": "ConfigMapVolumeSource", "emptyDir": "EmptyDirVolumeSource",
               "persistentVolumeClaim": "PersistentVolumeClaimVolumeSource",
               "projected": "ProjectedVolumeSource", "downwardAPI": "any"},
    "SecretVolumeSource": {"secretName": "str", "items": "[KeyToPath]", "defaultMode": "int",
                           "optional": "bool"},
    "ConfigMapVolumeSource": {"name": "str", "items": "[KeyToPath]", "defaultMode": "int",
                              "optional": "bool"},
    "KeyToPath": {"key": "str", "path": "str", "mode": "int"},
    "EmptyDirVolumeSource": {"medium": "str", "sizeLimit": "quantity"},
    "PersistentVolumeClaimVolumeSource": {"claimName": "str", "readOnly": "bool"},
    "ProjectedVolumeSource": {"sources": "[VolumeProjection]", "defaultMode": "int"},
    "VolumeProjection": {"secret": "ProjectionSource", "configMap": "ProjectionSource",
                         "downwardAPI": "any", "serviceAccountToken": "any"},
    "ProjectionSource": {"name": "str", "items": "[KeyToPath]", "optional": "bool"},
    # v1 Service
    "Service": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta",
                "spec": "ServiceSpec"},
    "ServiceSpec": {
        "type": "str", "selector": "strmap", "ports": "[ServicePort]", "clusterIP": "str",
        "clusterIPs": "[str]", "publishNotReadyAddresses": "bool", "sessionAffinity": "str",
        "sessionAffinityConfig": "any", "externalTrafficPolicy": "str",
        "internalTrafficPolicy": "str", "ipFamilies": "[str]", "ipFamilyPolicy": "str",
        "loadBalancerIP": "str", "loadBalancerSourceRanges": "[str]",
        "loadBalancerClass": "str", "allocateLoadBalancerNodePorts": "bool",
        "externalIPs": "[str]", "externalName": "str", "healthCheckNodePort": "int"},
    "ServicePort": {"name": "str", "port": "int", "targetPort": "intstr", "protocol": "str",
                    "appProtocol": "str", "nodePort": "int"},
    # policy/v1 PodDisruptionBudget
    "PodDisruptionBudget": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta",
                            "spec": "PodDisruptionBudgetSpec"},
    "PodDisruptionBudgetSpec": {"minAvailable": "intstr", "maxUnavailable": "intstr",
                                "selector": "LabelSelector",
                                "unhealthyPodEvictionPolicy": "str"},
    # v1 PersistentVolumeClaim
    "PersistentVolumeClaim": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta",
                              "spec": "PersistentVolumeClaimSpec"},
    "PersistentVolumeClaimSpec": {"accessModes": "[str]", "resources": "ResourceRequirements",
                                  "storageClassName": "str", "volumeMode": "str",
                                  "volumeName": "str", "selector": "LabelSelector",
                                  "dataSource": "any", "dataSourceRef": "any"},
    # v1 Secret, v1 ConfigMap
    "Secret": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta", "type": "str",
               "data": "strmap", "stringData": "strmap", "immutable": "bool"},
    "ConfigMap": {"apiVersion": "str", "kind": "str", "metadata": "ObjectMeta",
                  "data": "strmap", "binaryData": "strmap", "immutable": "bool"},
}

# The kinds a variant may hold, with the one apiVersion each is checked against.
KINDS = {
    "Deployment": "apps/v1",
    "Service": "v1",
    "PodDisruptionBudget": "policy/v1",
    "PersistentVolumeClaim": "v1",
    "Secret": "v1",
    "ConfigMap": "v1",
}

# Field values that must be one of a few.
ENUMS = {
    ("Container", "imagePullPolicy"): {"Always", "IfNotPresent", "Never"},
    ("ContainerPort", "protocol"): {"TCP", "UDP", "SCTP"},
    ("ServicePort", "protocol"): {"TCP", "UDP", "SCTP"},
    ("ServiceSpec", "type"): {"ClusterIP", "NodePort", "LoadBalancer", "ExternalName"},
    ("DeploymentStrategy", "type"): {"RollingUpdate", "Recreate"},
    ("SeccompProfile", "type"): {"RuntimeDefault", "Localhost", "Unconfined"},
    ("TopologySpreadConstraint", "whenUnsatisfiable"): {"DoNotSchedule", "ScheduleAnyway"},
    ("PodSecurityContext", "fsGroupChangePolicy"): {"OnRootMismatch", "Always"},
}

PVC_ACCESS_MODES = {"ReadWriteOnce", "ReadOnlyMany", "ReadWriteMany", "ReadWriteOncePod"}
WILDCARD_HOSTS = {"0.0.0.0", "[::]", "::", "*"}
SERVER_BINARY = "silhouette-server"
# Files the server reads, given by these flags; each must be mounted from a Secret.
SERVER_FILE_FLAGS = ("--tokens-file", "--tls-cert", "--tls-key", "--tls-client-ca")
# The server drains running calls for this long after SIGTERM (server/main.cc).
SERVER_DRAIN_S = 5

DNS1123_LABEL = re.compile(r"^[a-z0-9]([-a-z0-9]*[a-z0-9])?$")
DNS1035_LABEL = re.compile(r"^[a-z]([-a-z0-9]*[a-z0-9])?$")
DNS1123_SUBDOMAIN = re.compile(r"^[a-z0-9]([-a-z0-9]*[a-z0-9])?(\.[a-z0-9]([-a-z0-9]*[a-z0-9])?)*$")
LABEL_NAME = re.compile(r"^([A-Za-z0-9]([-A-Za-z0-9_.]*[A-Za-z0-9])?)?$")
ENV_NAME = re.compile(r"^[-._a-zA-Z][-._a-zA-Z0-9]*$")
VAR_REF = re.compile(r"(?<!\$)\$\(([-._a-zA-Z][-._a-zA-Z0-9]*)\)")
QUANTITY = re.compile(
    r"^([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+))"
    r"(?:([eE][+-]?[0-9]+)|(Ki|Mi|Gi|Ti|Pi|Ei|n|u|m|k|M|G|T|P|E))?$")
SUFFIX = {
    None: 1, "n": Fraction(1, 10**9), "u": Fraction(1, 10**6), "m": Fraction(1, 1000),
    "k": 10**3, "M": 10**6, "G": 10**9, "T": 10**12, "P": 10**15, "E": 10**18,
    "Ki": 2**10, "Mi": 2**20, "Gi": 2**30, "Ti": 2**40, "Pi": 2**50, "Ei": 2**60,
}


def parse_quantity(value):
    """A Kubernetes resource quantity as a Fraction, or None when it is not one."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return Fraction(value)
    if not isinstance(value, str):
        return None
    m = QUANTITY.match(value)
    if not m:
        return None
    number = Fraction(m.group(1))
    if m.group(2):
        return number * Fraction(10) ** int(m.group(2)[1:])
    return number * SUFFIX[m.group(3)]


def type_name(value):
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a mapping", type(None): "null"}
    return names.get(type(value), type(value).__name__)


def is_port_number(value):
    return isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= 65535


def valid_port_name(name):
    """IANA_SVC_NAME, as Kubernetes requires of container and service port names."""
    return (isinstance(name, str) and 1 <= len(name) <= 15 and DNS1123_LABEL.match(name)
            and "--" not in name and re.search("[a-z]", name) is not None)


def valid_label_key(key):
    if not isinstance(key, str) or not key:
        return False
    prefix, _, name = key.rpartition("/")
    if prefix and (len(prefix) > 253 or not DNS1123_SUBDOMAIN.match(prefix)):
        return False
    return 0 < len(name) <= 63 and LABEL_NAME.match(name) is not None


def valid_label_value(value):
    return isinstance(value, str) and len(value) <= 63 and LABEL_NAME.match(value) is not None


# ---- objects and reports -----------------------------------------------------------------


class Obj:
    def __init__(self, doc, path, example):
        self.doc = doc
        self.path = path            # the file it came from
        self.example = example      # from secrets-example/: never applied
        self.kind = doc.get("kind") if isinstance(doc.get("kind"), str) else "?"
        meta = doc.get("metadata") if isinstance(doc.get("metadata"), dict) else {}
        self.name = meta.get("name") if isinstance(meta.get("name"), str) else "?"

    @property
    def ref(self):
        return f"{self.kind}/{self.name}"


class Report:
    def __init__(self):
        self.problems = []

    def add(self, where, field, message):
        """where: an Obj or a file path."""
        if isinstance(where, Obj):
            prefix = f"{where.path}: {where.ref}"
        else:
            prefix = str(where)
        self.problems.append(f"{prefix}: {field}: {message}" if field else f"{prefix}: {message}")


def get(mapping, *keys, default=None):
    """Nested lookup that tolerates missing or mistyped levels (reported elsewhere)."""
    value = mapping
    for key in keys:
        if isinstance(key, int):
            if not isinstance(value, list) or key >= len(value):
                return default
        elif not isinstance(value, dict) or key not in value:
            return default
        value = value[key]
    return value


def as_list(value):
    return value if isinstance(value, list) else []


def as_dict(value):
    return value if isinstance(value, dict) else {}


# ---- schema walk -------------------------------------------------------------------------


def check_schema(value, spec, field, obj, report, owner=None):
    if spec == "any":
        return
    if spec.startswith("["):
        if not isinstance(value, list):
            report.add(obj, field, f"must be a list, is {type_name(value)}")
            return
        for i, item in enumerate(value):
            check_schema(item, spec[1:-1], f"{field}[{i}]", obj, report, owner)
        return
    if spec == "str":
        if not isinstance(value, str):
            report.add(obj, field, f"must be a string, is {type_name(value)} ({value!r}); quote it")
        return
    if spec == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            report.add(obj, field, f"must be an integer, is {type_name(value)} ({value!r})")
        return
    if spec == "bool":
        if not isinstance(value, bool):
            report.add(obj, field, f"must be true or false, is {type_name(value)} ({value!r})")
        return
    if spec == "intstr":
        if isinstance(value, bool) or not isinstance(value, (int, str)):
            report.add(obj, field, f"must be an integer or a string, is {type_name(value)}")
        return
    if spec == "quantity":
        if parse_quantity(value) is None:
            report.add(obj, field, f"{value!r} is not a resource quantity (e.g. 500m, 2, 512Mi)")
        return
    if spec in ("strmap", "quantitymap"):
        if not isinstance(value, dict):
            report.add(obj, field, f"must be a mapping, is {type_name(value)}")
            return
        for key, item in value.items():
            if not isinstance(key, str):
                report.add(obj, field, f"key {key!r} must be a string")
            elif spec == "strmap" and not isinstance(item, str):
                report.add(obj, f"{field}.{key}",
                           f"must be a string, is {type_name(item)} ({item!r}); quote it")
            elif spec == "quantitymap" and parse_quantity(item) is None:
                report.add(obj, f"{field}.{key}",
                           f"{item!r} is not a resource quantity (e.g. 500m, 2, 512Mi)")
        return
    fields = SCHEMA[spec]
    if not isinstance(value, dict):
        report.add(obj, field, f"must be a mapping ({spec}), is {type_name(value)}")
        return
    for key, item in value.items():
        sub = f"{field}.{key}" if field else str(key)
        if key not in fields:
            report.add(obj, sub, f"unknown field of {spec} (known to this check: "
                                 f"{', '.join(sorted(fields))}); if Kubernetes has it, "
                                 "add it to SCHEMA in deploy/k8s/check_manifests.py")
            continue
        check_schema(item, fields[key], sub, obj, report, spec)
        allowed = ENUMS.get((spec, key))
        if allowed and isinstance(item, str) and item not in allowed:
            report.add(obj, sub, f"{item!r} is not one of {', '.join(sorted(allowed))}")


# ---- the server's command line -------------------------------------------------------------


def server_flags(main_cc):
    """{flag: takes_a_value} from the CLI11 declarations in server/main.cc."""
    with open(main_cc, encoding="utf-8") as f:
        text = f.read()
    flags = {}
    for m in re.finditer(r'app\.add_(option|flag)\(\s*"([^"]+)"', text):
        for name in m.group(2).split(","):
            name = name.strip().lstrip("!")
            if name.startswith("--"):
                flags[name] = m.group(1) == "option"
    if "--listen" not in flags or "--store" not in flags:
        raise SystemExit(f"{main_cc}: found no --listen/--store declarations (app.add_option)")
    return flags


def parse_server_args(args, flags, obj, field, report):
    """The server's flags and values as a dict; problems reported."""
    values = {}
    i = 0
    while i < len(args):
        arg = args[i]
        where = f"{field}[{i}]"
        i += 1
        if not isinstance(arg, str):
            continue  # reported by the schema walk
        if not arg.startswith("--") or arg == "--":
            report.add(obj, where, f"{arg!r}: silhouette-server takes no positional arguments")
            continue
        name, eq, value = arg.partition("=")
        if name not in flags:
            close = sorted(f for f in flags if f.split("-")[2:3] == name.split("-")[2:3])
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            report.add(obj, where, f"unknown flag {name}: server/main.cc declares "
                                   f"{', '.join(sorted(flags))}{hint}")
            if not eq and i < len(args) and isinstance(args[i], str) and \
                    not args[i].startswith("--"):
                i += 1  # its value, most likely
            continue
        if flags[name] and not eq:
            if i >= len(args) or not isinstance(args[i], str):
                report.add(obj, where, f"{name} needs a value")
                continue
            value = args[i]
            i += 1
        if name in values:
            report.add(obj, where, f"{name} given twice: the server refuses that "
                                   "(\"At Most 1 required but received 2\")")
        values[name] = value if flags[name] else True
    return values


def split_host_port(address):
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        return None, None
    return host, int(port)


# ---- the checks of one variant -------------------------------------------------------------


def load_variant(directory, report):
    applied = sorted(f for pattern in ("*.yaml", "*.yml", "*.json")
                     for f in glob.glob(os.path.join(directory, pattern)))
    examples = sorted(f for pattern in ("*.yaml", "*.yml", "*.json")
                      for f in glob.glob(os.path.join(directory, "secrets-example", pattern)))
    if not applied:
        report.add(directory, None, "no manifest (*.yaml, *.yml, *.json) in this directory")
    objs = []
    for path, example in [(p, False) for p in applied] + [(p, True) for p in examples]:
        try:
            with open(path, encoding="utf-8") as f:
                docs = list(yaml.load_all(f, Loader=StrictLoader))
        except (yaml.YAMLError, UnicodeDecodeError) as e:
            report.add(path, None, f"not valid YAML: {e}".replace("\n", " "))
            continue
        for n, doc in enumerate(docs):
            if doc is None:
                continue
            if not isinstance(doc, dict):
                report.add(path, f"document {n + 1}", f"must be a mapping, is {type_name(doc)}")
                continue
            objs.append(Obj(doc, path, example))
    return objs


def check_object(obj, report):
    doc = obj.doc
    kind, api = doc.get("kind"), doc.get("apiVersion")
    if kind not in KINDS:
        report.add(obj, "kind", f"{kind!r}: not a kind these manifests use "
                                f"({', '.join(sorted(KINDS))})")
        return False
    if api != KINDS[kind]:
        report.add(obj, "apiVersion", f"{api!r}: {kind} is checked as {KINDS[kind]}")
    check_schema(doc, kind, "", obj, report)
    name = get(doc, "metadata", "name")
    pattern = DNS1035_LABEL if kind == "Service" else DNS1123_SUBDOMAIN
    limit = 63 if kind == "Service" else 253
    if not isinstance(name, str) or not name:
        report.add(obj, "metadata.name", "missing")
    elif len(name) > limit or not pattern.match(name):
        report.add(obj, "metadata.name", f"{name!r} is not a valid {kind} name")
    if "namespace" in as_dict(doc.get("metadata")):
        report.add(obj, "metadata.namespace", "set: leave it out, the namespace is chosen "
                                              "with `kubectl -n NS apply`")
    for part in ("metadata", "spec.template.metadata"):
        meta = get(doc, *part.split("."))
        for key, value in as_dict(get(meta, "labels", default={})).items():
            if not valid_label_key(key):
                report.add(obj, f"{part}.labels", f"{key!r} is not a valid label key")
            if not valid_label_value(value):
                report.add(obj, f"{part}.labels.{key}", f"{value!r} is not a valid label value")
        for key in as_dict(get(meta, "annotations", default={})):
            if not valid_label_key(key):
                report.add(obj, f"{part}.annotations", f"{key!r} is not a valid annotation key")
    return True


def selects(selector, labels):
    """selector (a matchLabels-like mapping) selects pods with these labels."""
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


class Pod:
    """What the checks of Services, PDBs and references need of a Deployment's pods."""

    def __init__(self, obj):
        self.obj = obj
        spec = obj.doc.get("spec") if isinstance(obj.doc.get("spec"), dict) else {}
        self.replicas = spec.get("replicas", 1)
        self.labels = as_dict(get(spec, "template", "metadata", "labels", default={}))
        self.annotations = as_dict(get(spec, "template", "metadata", "annotations", default={}))
        self.spec = as_dict(get(spec, "template", "spec", default={}))
        self.ports_by_name = {}
        self.port_numbers = set()
        for c in as_list(self.spec.get("containers")):
            for p in as_list(get(c, "ports", default=[])):
                if isinstance(p, dict):
                    if isinstance(p.get("name"), str):
                        self.ports_by_name[p["name"]] = p.get("containerPort")
                    if is_port_number(p.get("containerPort")):
                        self.port_numbers.add(p["containerPort"])

    def resolve(self, target):
        """The container port a Service targetPort (name or number) reaches, or None."""
        if isinstance(target, str):
            return self.ports_by_name.get(target)
        return target if target in self.port_numbers else None


def secret_keys(secret):
    return set(as_dict(secret.doc.get("data"))) | set(as_dict(secret.doc.get("stringData")))


def check_deployment(obj, defined, flags, report):
    spec = as_dict(obj.doc.get("spec"))
    replicas = spec.get("replicas")
    if "replicas" not in spec:
        report.add(obj, "spec.replicas", "missing: say how many replicas")
    elif not isinstance(replicas, int) or isinstance(replicas, bool) or replicas < 1:
        report.add(obj, "spec.replicas", f"{replicas!r}: must be an integer >= 1")
    selector = as_dict(spec.get("selector"))
    match = as_dict(selector.get("matchLabels"))
    labels = as_dict(get(spec, "template", "metadata", "labels", default={}))
    if selector.get("matchExpressions"):
        report.add(obj, "spec.selector.matchExpressions", "not supported by this check: "
                                                          "use matchLabels")
    if not match:
        report.add(obj, "spec.selector.matchLabels", "missing or empty")
    for key, value in match.items():
        if labels.get(key) != value:
            report.add(obj, f"spec.selector.matchLabels.{key}",
                       f"{value!r} does not match the pod template's label "
                       f"({labels.get(key)!r}): the Deployment would select none of its pods")
    strategy = as_dict(spec.get("strategy"))
    if strategy.get("type") == "Recreate" and "rollingUpdate" in strategy:
        report.add(obj, "spec.strategy.rollingUpdate", "not allowed with type Recreate")
    rolling = as_dict(strategy.get("rollingUpdate"))
    if rolling.get("maxSurge") in (0, "0%") and rolling.get("maxUnavailable") in (0, "0%"):
        report.add(obj, "spec.strategy.rollingUpdate", "maxSurge and maxUnavailable both 0: "
                                                       "a rollout could never proceed")

    pod_spec = as_dict(get(spec, "template", "spec", default={}))
    base = "spec.template.spec"
    pod_sc = as_dict(pod_spec.get("securityContext"))
    for key in ("hostNetwork", "hostPID", "hostIPC"):
        if pod_spec.get(key) is True:
            report.add(obj, f"{base}.{key}", "must not be true")
    grace = pod_spec.get("terminationGracePeriodSeconds")
    if isinstance(grace, int) and grace <= SERVER_DRAIN_S:
        report.add(obj, f"{base}.terminationGracePeriodSeconds",
                   f"{grace}: the server drains calls for {SERVER_DRAIN_S} s after SIGTERM; "
                   "give it longer before SIGKILL")

    # Volumes.
    volumes = {}
    for i, v in enumerate(as_list(pod_spec.get("volumes"))):
        if not isinstance(v, dict):
            continue
        where = f"{base}.volumes[{i}]"
        name = v.get("name")
        if name in volumes:
            report.add(obj, f"{where}.name", f"volume {name!r} defined twice")
        volumes[name] = v
        sources = [k for k in v if k != "name"]
        if len(sources) != 1:
            report.add(obj, where, f"needs exactly one volume source, has {sources or 'none'}")
        check_volume_references(obj, v, where, defined, report)
    used = set()
    sqlite_claims = set()  # claims holding a SQLite store: checked with the server's flags
    containers = as_list(pod_spec.get("containers"))
    if not containers:
        report.add(obj, f"{base}.containers", "missing or empty")
    names = set()
    for ci, c in enumerate(containers):
        if not isinstance(c, dict):
            continue
        cw = f"{base}.containers[{ci}]"
        if c.get("name") in names:
            report.add(obj, f"{cw}.name", f"container name {c.get('name')!r} used twice")
        names.add(c.get("name"))
        mounts = []
        paths = set()
        for mi, m in enumerate(as_list(c.get("volumeMounts"))):
            if not isinstance(m, dict):
                continue
            mw = f"{cw}.volumeMounts[{mi}]"
            if m.get("name") not in volumes:
                known = ", ".join(map(str, volumes)) or "none"
                report.add(obj, f"{mw}.name", f"no volume named {m.get('name')!r} in "
                                              f"{base}.volumes ({known})")
            used.add(m.get("name"))
            path = m.get("mountPath")
            if not isinstance(path, str) or not path.startswith("/"):
                report.add(obj, f"{mw}.mountPath", f"{path!r}: must be an absolute path")
            elif path.rstrip("/") in paths:
                report.add(obj, f"{mw}.mountPath", f"{path} mounted twice")
            else:
                paths.add(path.rstrip("/"))
                mounts.append(m)
        store_claim = check_container(obj, c, cw, pod_sc, volumes, mounts, defined, flags, report)
        if store_claim:
            sqlite_claims.add(store_claim)
    for name in volumes:
        if name not in used:
            report.add(obj, f"{base}.volumes", f"volume {name!r} is mounted by no container")

    # A ReadWriteOnce claim (the SQLite store): one pod at a time.
    for name, v in volumes.items():
        claim = get(v, "persistentVolumeClaim", "claimName")
        pvc = defined.get(("PersistentVolumeClaim", claim))
        if pvc is None or claim in sqlite_claims:
            continue
        modes = set(as_list(get(pvc.doc, "spec", "accessModes", default=[])))
        if modes & {"ReadWriteOnce", "ReadWriteOncePod"} and not modes & {"ReadWriteMany"}:
            if replicas != 1:
                report.add(obj, "spec.replicas", f"{replicas!r}: the pods mount the "
                                                 f"{'/'.join(sorted(modes))} claim {claim}: "
                                                 "must be 1")
            if strategy.get("type") != "Recreate":
                report.add(obj, "spec.strategy.type",
                           f"{strategy.get('type', 'RollingUpdate (the default)')}: the pods "
                           f"mount the claim {claim}, which one pod at a time may use: must "
                           "be Recreate (a rolling update starts the new pod first)")


def item_keys(source):
    """The keys a secret/configMap volume source picks with `items`."""
    return [i.get("key") for i in as_list(get(source, "items", default=[])) if isinstance(i, dict)]


def check_volume_references(obj, volume, where, defined, report):
    if "secret" in volume:
        source = as_dict(volume["secret"])
        check_secret_ref(obj, source.get("secretName"), item_keys(source), f"{where}.secret",
                         defined, report)
        mode = source.get("defaultMode")
        if isinstance(mode, int) and not 0 <= mode <= 0o777:
            report.add(obj, f"{where}.secret.defaultMode", f"{mode}: must be 0..0777")
    if "configMap" in volume:
        source = as_dict(volume["configMap"])
        check_configmap_ref(obj, source.get("name"), item_keys(source), f"{where}.configMap",
                            defined, report)
    if "persistentVolumeClaim" in volume:
        claim = get(volume, "persistentVolumeClaim", "claimName")
        if ("PersistentVolumeClaim", claim) not in defined:
            report.add(obj, f"{where}.persistentVolumeClaim.claimName",
                       f"no PersistentVolumeClaim {claim!r} in this variant")
    for si, projection in enumerate(as_list(get(volume, "projected", "sources", default=[]))):
        sw = f"{where}.projected.sources[{si}]"
        source = get(projection, "secret")
        if isinstance(source, dict):
            check_secret_ref(obj, source.get("name"), item_keys(source), f"{sw}.secret",
                             defined, report)
        source = get(projection, "configMap")
        if isinstance(source, dict):
            check_configmap_ref(obj, source.get("name"), item_keys(source), f"{sw}.configMap",
                                defined, report)


def check_secret_ref(obj, name, keys, where, defined, report):
    secret = defined.get(("Secret", name))
    if secret is None:
        report.add(obj, where, f"Secret {name!r} is defined nowhere in this variant "
                               "(its placeholder belongs in secrets-example/)")
        return
    have = secret_keys(secret)
    for key in keys:
        if key not in have:
            report.add(obj, where, f"Secret {name} has no key {key!r} "
                                   f"(it has {', '.join(sorted(have)) or 'none'})")


def check_configmap_ref(obj, name, keys, where, defined, report):
    cm = defined.get(("ConfigMap", name))
    if cm is None:
        report.add(obj, where, f"ConfigMap {name!r} is defined nowhere in this variant")
        return
    have = set(as_dict(cm.doc.get("data"))) | set(as_dict(cm.doc.get("binaryData")))
    for key in keys:
        if key not in have:
            report.add(obj, where, f"ConfigMap {name} has no key {key!r}")


def effective(container_sc, pod_sc, key):
    if key in container_sc:
        return container_sc[key]
    return pod_sc.get(key)


def mount_for(path, mounts):
    """The mount that holds `path` (the longest mountPath prefix), and the path inside it."""
    best = None
    for m in mounts:
        root = m["mountPath"].rstrip("/") or "/"
        if path == root or path.startswith(root.rstrip("/") + "/"):
            if best is None or len(root) > len(best["mountPath"].rstrip("/")):
                best = m
    if best is None:
        return None, None
    return best, path[len(best["mountPath"].rstrip("/")):].lstrip("/")


def check_container(obj, c, cw, pod_sc, volumes, mounts, defined, flags, report):
    image = c.get("image")
    if not isinstance(image, str) or not image.strip() or re.search(r"\s", image):
        report.add(obj, f"{cw}.image", f"{image!r}: must be set, without spaces")
    if "imagePullPolicy" not in c:
        report.add(obj, f"{cw}.imagePullPolicy", "missing: with the tag latest (or none) "
                                                 "Kubernetes defaults to Always; say which")

    # Ports.
    port_names, port_numbers = {}, set()
    for pi, p in enumerate(as_list(c.get("ports"))):
        if not isinstance(p, dict):
            continue
        pw = f"{cw}.ports[{pi}]"
        number, name = p.get("containerPort"), p.get("name")
        if not is_port_number(number):
            report.add(obj, f"{pw}.containerPort", f"{number!r}: must be a port number 1..65535")
        elif number in port_numbers:
            report.add(obj, f"{pw}.containerPort", f"{number} listed twice")
        port_numbers.add(number)
        if name is None:
            report.add(obj, f"{pw}.name", "missing: name every port (Services refer to names)")
        elif not valid_port_name(name):
            report.add(obj, f"{pw}.name", f"{name!r}: must be at most 15 lowercase letters, "
                                          "digits and '-', with a letter")
        elif name in port_names:
            report.add(obj, f"{pw}.name", f"{name!r} used twice")
        else:
            port_names[name] = number

    # Environment.
    env = {}
    for ei, e in enumerate(as_list(c.get("env"))):
        if not isinstance(e, dict):
            continue
        ew = f"{cw}.env[{ei}]"
        name = e.get("name")
        if not isinstance(name, str) or not ENV_NAME.match(name):
            report.add(obj, f"{ew}.name", f"{name!r} is not a valid variable name")
        elif name in env:
            report.add(obj, f"{ew}.name", f"{name} defined twice")
        env[name] = e
        if ("value" in e) == ("valueFrom" in e):
            report.add(obj, ew, "needs exactly one of value and valueFrom")
        source = as_dict(e.get("valueFrom"))
        if "valueFrom" in e and len(source) != 1:
            report.add(obj, f"{ew}.valueFrom", "needs exactly one source")
        if "secretKeyRef" in source:
            ref = as_dict(source["secretKeyRef"])
            check_secret_ref(obj, ref.get("name"), [ref.get("key")], f"{ew}.valueFrom.secretKeyRef",
                             defined, report)
        if "configMapKeyRef" in source:
            ref = as_dict(source["configMapKeyRef"])
            check_configmap_ref(obj, ref.get("name"), [ref.get("key")],
                                f"{ew}.valueFrom.configMapKeyRef", defined, report)
    for fi, f in enumerate(as_list(c.get("envFrom"))):
        if isinstance(get(f, "secretRef"), dict):
            check_secret_ref(obj, get(f, "secretRef", "name"), [], f"{cw}.envFrom[{fi}].secretRef",
                             defined, report)
        if isinstance(get(f, "configMapRef"), dict):
            check_configmap_ref(obj, get(f, "configMapRef", "name"), [],
                                f"{cw}.envFrom[{fi}].configMapRef", defined, report)
    for part in ("command", "args"):
        for ai, arg in enumerate(as_list(c.get(part))):
            for var in VAR_REF.findall(arg) if isinstance(arg, str) else []:
                if var not in env:
                    report.add(obj, f"{cw}.{part}[{ai}]",
                               f"$({var}) refers to no variable in {cw}.env: Kubernetes "
                               "would pass it on literally")

    # Resources.
    requests = as_dict(get(c, "resources", "requests", default={}))
    limits = as_dict(get(c, "resources", "limits", default={}))
    for resource in ("cpu", "memory"):
        if resource not in requests:
            report.add(obj, f"{cw}.resources.requests", f"no {resource} request")
        if resource not in limits:
            report.add(obj, f"{cw}.resources.limits", f"no {resource} limit")
    for resource, value in requests.items():
        request, limit = parse_quantity(value), parse_quantity(limits.get(resource))
        if request is not None and request <= 0:
            report.add(obj, f"{cw}.resources.requests.{resource}", f"{value!r}: must be > 0")
        if request is not None and limit is not None and request > limit:
            report.add(obj, f"{cw}.resources.requests.{resource}",
                       f"{value!r} is more than the limit {limits[resource]!r}")

    # Security.
    sc = as_dict(c.get("securityContext"))
    if effective(sc, pod_sc, "runAsNonRoot") is not True:
        report.add(obj, f"{cw}.securityContext", "runAsNonRoot must be true (here or in the "
                                                 "pod's securityContext)")
    if effective(sc, pod_sc, "runAsUser") == 0:
        report.add(obj, f"{cw}.securityContext", "runAsUser 0 (root)")
    if sc.get("allowPrivilegeEscalation") is not False:
        report.add(obj, f"{cw}.securityContext.allowPrivilegeEscalation", "must be false")
    if sc.get("privileged") is True:
        report.add(obj, f"{cw}.securityContext.privileged", "must not be true")
    if sc.get("readOnlyRootFilesystem") is not True:
        report.add(obj, f"{cw}.securityContext.readOnlyRootFilesystem",
                   "must be true (mount an emptyDir where the container writes)")
    drop = as_list(get(sc, "capabilities", "drop", default=[]))
    if "ALL" not in drop:
        report.add(obj, f"{cw}.securityContext.capabilities.drop", "must contain ALL")
    if get(sc, "capabilities", "add"):
        report.add(obj, f"{cw}.securityContext.capabilities.add", "the server needs none")

    # The server: its flags, ports and probes.
    command = as_list(c.get("command"))
    is_server = bool(command) and isinstance(command[0], str) and \
        os.path.basename(command[0]) == SERVER_BINARY
    if not command and isinstance(image, str) and "silhouette" in image:
        report.add(obj, f"{cw}.command", "missing: the image's ENTRYPOINT already passes "
                                         "--listen and --store, and the server refuses a flag "
                                         "given twice; set command: "
                                         "[/usr/local/bin/silhouette-server]")
    if not is_server:
        return None
    if len(command) > 1:
        report.add(obj, f"{cw}.command", "only the binary; put the flags in args")
    values = parse_server_args(as_list(c.get("args")), flags, obj, f"{cw}.args", report)

    grpc_port = port_names.get("grpc")
    if grpc_port is None:
        report.add(obj, f"{cw}.ports", "no port named grpc")
    listen = values.get("--listen")
    if not isinstance(listen, str):
        report.add(obj, f"{cw}.args", "no --listen (the default 127.0.0.1:50051 is unreachable "
                                      "from outside the pod)")
    else:
        host, port = split_host_port(listen)
        if host not in WILDCARD_HOSTS:
            report.add(obj, f"{cw}.args", f"--listen {listen}: listen on 0.0.0.0 or [::], or "
                                          "neither the kubelet's probes nor clients reach it")
        if grpc_port is not None and port != grpc_port:
            report.add(obj, f"{cw}.args", f"--listen {listen}: not the port named grpc "
                                          f"({grpc_port})")

    metrics = values.get("--metrics-listen")
    metrics_port = port_names.get("metrics")
    if isinstance(metrics, str) and metrics:
        host, port = split_host_port(metrics)
        if host not in WILDCARD_HOSTS:
            report.add(obj, f"{cw}.args", f"--metrics-listen {metrics}: listen on 0.0.0.0 or "
                                          "[::], or Prometheus cannot scrape it")
        if metrics_port is None:
            report.add(obj, f"{cw}.ports", "--metrics-listen is set but no port is named metrics")
        elif port != metrics_port:
            report.add(obj, f"{cw}.args", f"--metrics-listen {metrics}: not the port named "
                                          f"metrics ({metrics_port})")
    elif metrics_port is not None:
        report.add(obj, f"{cw}.ports", f"port metrics ({metrics_port}) but no --metrics-listen: "
                                       "nothing listens there")

    if "--tokens-file" not in values:
        report.add(obj, f"{cw}.args", "no --tokens-file: the server then admits every call and "
                                      "therefore listens on loopback only, out of reach of "
                                      "clients and probes")
    for flag in SERVER_FILE_FLAGS:
        path = values.get(flag)
        if not isinstance(path, str):
            continue
        if not path.startswith("/"):
            report.add(obj, f"{cw}.args", f"{flag} {path}: give an absolute path")
            continue
        mount, inside = mount_for(path, mounts)
        volume = volumes.get(mount["name"]) if mount else None
        if volume is None or not ("secret" in volume or "projected" in volume):
            report.add(obj, f"{cw}.args", f"{flag} {path}: not in a volume mounted from a Secret")
            continue
        if "secret" in volume:
            source = as_dict(volume["secret"])
            items = [i for i in as_list(source.get("items")) if isinstance(i, dict)]
            secret = defined.get(("Secret", source.get("secretName")))
            if items:
                files = [i.get("path") for i in items]
            else:
                files = sorted(secret_keys(secret)) if secret else []
            if inside not in files:
                have = ", ".join(map(str, files)) or "none"
                report.add(obj, f"{cw}.args", f"{flag} {path}: the volume {mount['name']} "
                                              f"mounted at {mount['mountPath']} has no file "
                                              f"{inside!r} (it has {have})")
    tls = "--tls-cert" in values or "--tls-key" in values
    if ("--tls-cert" in values) != ("--tls-key" in values):
        report.add(obj, f"{cw}.args", "--tls-cert and --tls-key go together")

    store = values.get("--store")
    sqlite = False
    if not isinstance(store, str):
        report.add(obj, f"{cw}.args", "no --store (the default data/silhouette.db is on the "
                                      "read-only root file system)")
    elif re.match(r"^postgres(ql)?://", store):
        report.add(obj, f"{cw}.args", "--store with a literal connection string: credentials "
                                      "belong in a Secret (env valueFrom.secretKeyRef, "
                                      "--store $(VAR))")
    elif VAR_REF.fullmatch(store):
        var = VAR_REF.fullmatch(store).group(1)
        ref = as_dict(get(env.get(var, {}), "valueFrom", "secretKeyRef", default={}))
        if var in env and not ref:
            report.add(obj, f"{cw}.args", f"--store $({var}): the connection string holds a "
                                          "password; take the variable from a Secret")
        secret = defined.get(("Secret", ref.get("name")))
        value = as_dict(secret.doc.get("stringData")).get(ref.get("key")) if secret else None
        if isinstance(value, str) and not re.match(r"^postgres(ql)?://", value):
            report.add(secret, f"stringData.{ref.get('key')}",
                       "the store connection string must start with postgresql://")
    elif store == ":memory:" or not store.startswith("/"):
        report.add(obj, f"{cw}.args", f"--store {store}: a Deployment needs an absolute path on "
                                      "a PersistentVolumeClaim or a PostgreSQL connection string")
    else:
        sqlite = True
        mount, _ = mount_for(store, mounts)
        volume = volumes.get(mount["name"]) if mount else None
        if volume is None or "persistentVolumeClaim" not in volume:
            report.add(obj, f"{cw}.args", f"--store {store}: the SQLite file must be on a "
                                          "mounted PersistentVolumeClaim (elsewhere it is lost "
                                          "with the pod, or on the read-only root)")
        elif mount.get("readOnly") is True or \
                get(volume, "persistentVolumeClaim", "readOnly") is True:
            report.add(obj, f"{cw}.args", f"--store {store}: its volume is mounted read-only")
    spec = as_dict(obj.doc.get("spec"))
    store_claim = None
    if sqlite:
        store_claim = get(volumes.get(mount["name"]) if mount else None,
                          "persistentVolumeClaim", "claimName")
        if spec.get("replicas") != 1:
            report.add(obj, "spec.replicas", f"{spec.get('replicas')!r}: a SQLite store may be "
                                             "opened by one server only: must be 1")
        if get(spec, "strategy", "type") != "Recreate":
            report.add(obj, "spec.strategy.type", "a SQLite store: must be Recreate, so the old "
                                                  "pod is gone before the new one opens the file")

    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        check_probe(obj, c.get(probe), f"{cw}.{probe}", probe, grpc_port, tls, report)
    return store_claim


def check_probe(obj, probe, where, kind, grpc_port, tls, report):
    if probe is None:
        if kind != "startupProbe":
            report.add(obj, where, "missing")
        return
    if not isinstance(probe, dict):
        return
    handlers = [k for k in ("exec", "httpGet", "tcpSocket", "grpc") if k in probe]
    if len(handlers) != 1:
        report.add(obj, where, f"needs exactly one of exec, httpGet, tcpSocket, grpc; has "
                               f"{handlers or 'none'}")
        return
    for key in ("periodSeconds", "timeoutSeconds", "failureThreshold", "successThreshold"):
        value = probe.get(key)
        if isinstance(value, int) and value < 1:
            report.add(obj, f"{where}.{key}", f"{value}: must be >= 1")
    if kind != "readinessProbe" and probe.get("successThreshold", 1) != 1:
        report.add(obj, f"{where}.successThreshold", "must be 1 for liveness and startup probes")
    if tls:
        # The kubelet's gRPC probe speaks plaintext only: against a TLS port it fails.
        command = as_list(get(probe, "exec", "command", default=[]))
        if handlers != ["exec"] or not command or not str(command[0]).endswith("/silhouette") \
                or "health" not in command or "--tls-ca" not in command:
            report.add(obj, where, "the server serves TLS, which the kubelet's gRPC probe cannot "
                                   "speak: use exec with the image's client "
                                   "(/usr/local/bin/silhouette --tls-ca ... health)")
            return
        asks_liveness = "--service" in command and \
            command.index("--service") + 1 < len(command) and \
            command[command.index("--service") + 1] == "liveness"
        if asks_liveness != (kind == "livenessProbe"):
            report.add(obj, where, "the liveness probe runs `health --service liveness`, the "
                                   "others plain `health` (the overall status)")
        return
    if handlers != ["grpc"]:
        report.add(obj, where, f"{handlers[0]}: use the native gRPC probe (grpc: port: ...) "
                               "on the port named grpc")
        return
    port = get(probe, "grpc", "port")
    if grpc_port is not None and port != grpc_port:
        report.add(obj, f"{where}.grpc.port", f"{port!r} is not the container's port named "
                                              f"grpc ({grpc_port}), which the server listens on")
    # Readiness and startup ask the overall status (""); liveness asks `liveness`, which
    # stays SERVING while a replica waits for its database (server/grpc/readiness.h).
    want = "liveness" if kind == "livenessProbe" else ""
    service = get(probe, "grpc", "service", default="")
    if service != want:
        report.add(obj, f"{where}.grpc.service",
                   f"{service!r}: " + ("must be 'liveness' (the overall status is readiness: "
                                       "a replica waiting for its database would be restarted)"
                                       if want else "leave service out (the overall status)"))


def check_service(obj, pods, report):
    spec = as_dict(obj.doc.get("spec"))
    selector = as_dict(spec.get("selector"))
    if not selector:
        report.add(obj, "spec.selector", "missing or empty")
        return []
    selected = [p for p in pods if selects(selector, p.labels)]
    if not selected:
        known = ", ".join(str(p.labels) for p in pods) or "none"
        report.add(obj, "spec.selector", f"{selector} selects no Deployment's pods in this "
                                         f"variant ({known})")
    headless = spec.get("clusterIP") == "None"
    if headless and spec.get("type", "ClusterIP") != "ClusterIP":
        report.add(obj, "spec.type", "a headless Service (clusterIP: None) must be ClusterIP")
    ports = as_list(spec.get("ports"))
    if not ports:
        report.add(obj, "spec.ports", "missing or empty")
    names, numbers, targets = set(), set(), []
    for i, p in enumerate(ports):
        if not isinstance(p, dict):
            continue
        pw = f"spec.ports[{i}]"
        if not valid_port_name(p.get("name")):
            report.add(obj, f"{pw}.name", f"{p.get('name')!r}: name every port (at most 15 "
                                          "lowercase letters, digits and '-')")
        elif p["name"] in names:
            report.add(obj, f"{pw}.name", f"{p['name']!r} used twice")
        names.add(p.get("name"))
        if not is_port_number(p.get("port")):
            report.add(obj, f"{pw}.port", f"{p.get('port')!r}: must be a port number 1..65535")
        elif p["port"] in numbers:
            report.add(obj, f"{pw}.port", f"{p['port']} used twice")
        numbers.add(p.get("port"))
        target = p.get("targetPort", p.get("port"))
        for pod in selected:
            reached = pod.resolve(target)
            if reached is None:
                have = ", ".join(f"{n} {v}" for n, v in sorted(pod.ports_by_name.items()))
                report.add(obj, f"{pw}.targetPort",
                           f"{target!r} is no container port of {pod.obj.ref} (it has {have})")
            else:
                targets.append((pod, reached))
    return [(pod, port, headless) for pod, port in targets]


def check_prometheus(obj, field, annotations, pods, report):
    """prometheus.io/* annotations (on a pod template or a Service) must name the metrics port."""
    if not any(k.startswith("prometheus.io/") for k in annotations):
        return False
    scrape = annotations.get("prometheus.io/scrape")
    if scrape not in ("true", "false"):
        report.add(obj, f"{field}.prometheus.io/scrape", f"{scrape!r}: \"true\" or \"false\"")
    port = annotations.get("prometheus.io/port")
    for pod in pods:
        metrics = pod.ports_by_name.get("metrics")
        if metrics is None:
            report.add(obj, field, f"prometheus.io annotations, but {pod.obj.ref} has no port "
                                   "named metrics")
        elif port != str(metrics):
            report.add(obj, f"{field}.prometheus.io/port",
                       f"{port!r} is not the metrics port of {pod.obj.ref} ({metrics})")
    path = annotations.get("prometheus.io/path", "/metrics")
    if path != "/metrics":
        report.add(obj, f"{field}.prometheus.io/path", f"{path!r}: the server serves /metrics")
    return scrape == "true"


def check_pdb(obj, pods, report):
    spec = as_dict(obj.doc.get("spec"))
    match = as_dict(get(spec, "selector", "matchLabels", default={}))
    if not match:
        report.add(obj, "spec.selector.matchLabels", "missing or empty")
        return []
    selected = [p for p in pods if selects(match, p.labels)]
    if not selected:
        report.add(obj, "spec.selector", f"{match} selects no Deployment's pods in this variant")
    given = [k for k in ("minAvailable", "maxUnavailable") if k in spec]
    if len(given) != 1:
        report.add(obj, "spec", "needs exactly one of minAvailable and maxUnavailable")
        return selected
    key, value = given[0], spec[given[0]]
    for pod in selected:
        replicas = pod.replicas if isinstance(pod.replicas, int) else 1
        if isinstance(value, str) and value.endswith("%") and value[:-1].isdigit():
            count = math.ceil(int(value[:-1]) * replicas / 100)
        elif isinstance(value, int) and not isinstance(value, bool):
            count = value
        else:
            report.add(obj, f"spec.{key}", f"{value!r}: an integer or a percentage")
            continue
        allowed = count if key == "maxUnavailable" else replicas - count
        if allowed < 1:
            report.add(obj, f"spec.{key}", f"{value!r} with {replicas} replica(s) of "
                                           f"{pod.obj.ref} allows no eviction: node drains "
                                           "would hang")
    return selected


def check_variant(directory, flags, report):
    objs = load_variant(directory, report)
    valid = [o for o in objs if check_object(o, report)]
    defined = {}
    for o in valid:
        key = (o.kind, o.name)
        if key in defined:
            report.add(o, None, f"defined twice (also in {defined[key].path})")
        defined[key] = o
        if o.kind == "Secret" and not o.example:
            report.add(o, None, "a Secret among the applied manifests: credentials do not belong "
                                "in the repository; put a placeholder in secrets-example/ and "
                                "create the real one with kubectl create secret")
        if o.example and o.kind != "Secret":
            report.add(o, None, "secrets-example/ holds only Secret placeholders")
        if o.example and o.kind == "Secret":
            if "data" in o.doc:
                report.add(o, "data", "use stringData with placeholders (CHANGE-ME), not data")
            for key, value in as_dict(o.doc.get("stringData")).items():
                if isinstance(value, str) and "CHANGE-ME" not in value:
                    report.add(o, f"stringData.{key}", "not a placeholder: a placeholder value "
                                                       "contains CHANGE-ME")
    deployments = [o for o in valid if o.kind == "Deployment" and not o.example]
    pods = [Pod(o) for o in deployments]
    for o in deployments:
        check_deployment(o, defined, flags, report)
    if not deployments:
        report.add(directory, None, "no Deployment")

    exposed = []          # (pod, container port, headless) reached through Services
    metrics_scraped = {}  # Deployment ref -> scraped by annotation
    for o in valid:
        if o.kind == "Service":
            exposed += check_service(o, pods, report)
            selector = as_dict(get(o.doc, "spec", "selector", default={}))
            selected = [p for p in pods if selects(selector, p.labels)]
            if check_prometheus(o, "metadata.annotations",
                                as_dict(get(o.doc, "metadata", "annotations", default={})),
                                selected, report):
                for p in selected:
                    metrics_scraped[p.obj.ref] = True
    pdbs = {}
    for o in valid:
        if o.kind == "PodDisruptionBudget":
            for p in check_pdb(o, pods, report):
                pdbs[p.obj.ref] = o
        if o.kind == "PersistentVolumeClaim":
            spec = as_dict(o.doc.get("spec"))
            modes = as_list(spec.get("accessModes"))
            if not modes or not set(modes) <= PVC_ACCESS_MODES:
                report.add(o, "spec.accessModes", f"{modes!r}: one or more of "
                                                  f"{', '.join(sorted(PVC_ACCESS_MODES))}")
            storage = parse_quantity(get(spec, "resources", "requests", "storage"))
            if storage is None or storage <= 0:
                report.add(o, "spec.resources.requests.storage", "missing or not a size")
            if not any(get(v, "persistentVolumeClaim", "claimName") == o.name
                       for p in pods for v in as_list(p.spec.get("volumes"))):
                report.add(o, None, "mounted by no Deployment of this variant")

    for pod in pods:
        if check_prometheus(pod.obj, "spec.template.metadata.annotations", pod.annotations,
                            [pod], report):
            metrics_scraped[pod.obj.ref] = True
        metrics = pod.ports_by_name.get("metrics")
        if metrics is not None and not metrics_scraped.get(pod.obj.ref) and not any(
                p is pod and port == metrics for p, port, _ in exposed):
            report.add(pod.obj, None, f"the metrics port {metrics} is neither annotated for "
                                      "Prometheus nor behind a Service")
        grpc = pod.ports_by_name.get("grpc")
        if grpc is not None and not any(p is pod and port == grpc for p, port, _ in exposed):
            report.add(pod.obj, None, f"no Service exposes the gRPC port {grpc}")
        if isinstance(pod.replicas, int) and pod.replicas > 1:
            if not any(p is pod and port == grpc and headless for p, port, headless in exposed):
                report.add(pod.obj, None, f"{pod.replicas} replicas but no headless Service "
                                          "(clusterIP: None) exposes the gRPC port: clients could "
                                          "not balance over the replicas (dns:/// and round_robin)")
            if pod.obj.ref not in pdbs:
                report.add(pod.obj, None, f"{pod.replicas} replicas but no PodDisruptionBudget "
                                          "selects them")
    return valid


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server-main",
                        default=os.path.join(here, "..", "..", "server", "main.cc"),
                        help="server/main.cc, whose CLI11 declarations list the server's flags")
    parser.add_argument("variants", nargs="+",
                        help="variant directories (deploy/k8s/replicated ...)")
    args = parser.parse_args(argv)
    flags = server_flags(args.server_main)
    report = Report()
    summary = []
    for directory in args.variants:
        if not os.path.isdir(directory):
            report.add(directory, None, "not a directory")
            continue
        before = len(report.problems)
        objs = check_variant(directory, flags, report)
        applied = [o.ref for o in objs if not o.example]
        examples = [o.ref for o in objs if o.example]
        if len(report.problems) == before:
            summary.append(f"ok: {directory}: {', '.join(applied)}"
                           + (f" (+ placeholders {', '.join(examples)})" if examples else ""))
    for line in report.problems:
        print(f"FAIL: {line}")
    for line in summary:
        print(line)
    if report.problems:
        print(f"check_manifests: {len(report.problems)} problem(s)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
