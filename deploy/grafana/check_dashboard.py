#!/usr/bin/python3
"""Checks deploy/grafana/silhouette.json, the Grafana dashboard of the server's metrics.

    check_dashboard.py DASHBOARD.json [--metrics SCRAPE.txt]

Always: the file is JSON, a dashboard (title, uid, panels), each panel with a unique id,
a title, a type, a grid position and PromQL targets on the dashboard's data-source
variable. With --metrics (a /metrics scrape of a server that has recognised and
trained, in Prometheus's text format): every silhouette_* series a query names is one
the server exports, and every label a query selects on or aggregates by is one of that
series' labels (or Prometheus's own `instance`, `job`, or a histogram's `le`).
Prints each problem and exits 1; exits 0 when there is none. Debian's python3 only.
"""

import argparse
import json
import re
import sys

NAME = re.compile(r"\b(silhouette_[a-z0-9_]+)\b")
SELECTOR = re.compile(r"\b(silhouette_[a-z0-9_]+)\{([^}]*)\}")
BY = re.compile(r"\bby\s*\(([^)]*)\)")
LABEL_KEY = re.compile(r"([a-zA-Z_][a-zA-Z0-9_]*)\s*(?:=~|!~|!=|=)")
PROMETHEUS_LABELS = {"instance", "job"}


def parse_scrape(text):
    """{sample name: set of label keys} of a text-format scrape."""
    series = {}
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        m = re.match(r"([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([^}]*)\})?\s", line)
        if not m:
            continue
        keys = set(re.findall(r'([a-zA-Z_][a-zA-Z0-9_]*)="', m.group(3) or ""))
        series.setdefault(m.group(1), set()).update(keys)
    return series


def queries(dashboard):
    """(where, expr) of every PromQL query: panel targets and query variables."""
    out = []
    for panel in dashboard.get("panels", []):
        for target in panel.get("targets", []):
            out.append((f"panel {panel.get('id')} ({panel.get('title')!r}) target "
                        f"{target.get('refId')}", target.get("expr", "")))
    for var in dashboard.get("templating", {}).get("list", []):
        if var.get("type") == "query":
            q = var.get("query")
            out.append((f"variable {var.get('name')}",
                        q.get("query", "") if isinstance(q, dict) else str(q)))
    return out


def check_structure(dashboard):
    problems = []
    for key in ("title", "uid", "panels"):
        if key not in dashboard:
            problems.append(f"dashboard: no {key}")
    variables = {v.get("name") for v in dashboard.get("templating", {}).get("list", [])}
    if "datasource" not in variables:
        problems.append("templating: no datasource variable (the panels name ${datasource})")
    ids = set()
    for i, panel in enumerate(dashboard.get("panels", [])):
        where = f"panels[{i}]"
        for key in ("id", "title", "type", "gridPos", "targets"):
            if key not in panel:
                problems.append(f"{where}: no {key}")
        if panel.get("id") in ids:
            problems.append(f"{where}: id {panel.get('id')} twice")
        ids.add(panel.get("id"))
        if not panel.get("targets"):
            problems.append(f"{where}: no query")
        for t, target in enumerate(panel.get("targets", [])):
            if not target.get("expr"):
                problems.append(f"{where}.targets[{t}]: empty expr")
            if target.get("datasource", {}).get("uid") != "${datasource}":
                problems.append(f"{where}.targets[{t}]: datasource is not ${{datasource}}")
    return problems


def check_against(dashboard, series):
    problems = []
    for where, expr in queries(dashboard):
        names = set(NAME.findall(expr))
        if not names:
            problems.append(f"{where}: names no silhouette_* series: {expr}")
        for name in sorted(names):
            if name not in series:
                problems.append(f"{where}: {name} is not a series the server exports")
        known = set().union(*(series.get(n, set()) for n in names)) | PROMETHEUS_LABELS
        for name, body in SELECTOR.findall(expr):
            for key in LABEL_KEY.findall(body):
                if key not in series.get(name, set()) | PROMETHEUS_LABELS:
                    problems.append(f"{where}: {name} has no label {key!r}")
        for group in BY.findall(expr):
            for key in (k.strip() for k in group.split(",") if k.strip()):
                buckets = any(n.endswith("_bucket") for n in names)
                if key not in known and not (key == "le" and buckets):
                    problems.append(f"{where}: by ({key}): no such label on {sorted(names)}")
    return problems


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dashboard")
    parser.add_argument("--metrics", help="a /metrics scrape (Prometheus text format)")
    args = parser.parse_args(argv)
    try:
        with open(args.dashboard, encoding="utf-8") as f:
            dashboard = json.load(f)
    except (OSError, ValueError) as e:
        print(f"{args.dashboard}: {e}")
        return 1
    problems = check_structure(dashboard)
    if args.metrics:
        with open(args.metrics, encoding="utf-8") as f:
            problems += check_against(dashboard, parse_scrape(f.read()))
    for p in problems:
        print(f"{args.dashboard}: {p}")
    if not problems:
        n = len(queries(dashboard))
        print(f"{args.dashboard}: {len(dashboard['panels'])} panels, {n} queries" +
              (", every series and label exported" if args.metrics else ""))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
