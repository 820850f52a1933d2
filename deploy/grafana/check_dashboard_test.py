#!/usr/bin/python3
"""Tests of check_dashboard.py: the shipped dashboard passes its structure check, and each
of a set of broken dashboards or scrapes is refused with the problem named."""

import copy
import json
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import check_dashboard  # noqa: E402

# A scrape as the server writes it (one series of each kind the test dashboard names).
SCRAPE = """# TYPE silhouette_requests_total counter
silhouette_requests_total{code="0",method="/silhouette.v1.Models/ListClasses"} 2
# TYPE silhouette_request_duration_seconds histogram
silhouette_request_duration_seconds_bucket{method="/m",le="0.1"} 1
silhouette_request_duration_seconds_count{method="/m"} 1
silhouette_request_duration_seconds_sum{method="/m"} 0.01
"""

DASHBOARD = {
    "title": "t", "uid": "u",
    "templating": {"list": [{"name": "datasource", "type": "datasource"}]},
    "panels": [{
        "id": 1, "title": "p", "type": "timeseries", "gridPos": {"x": 0, "y": 0, "w": 1, "h": 1},
        "targets": [
            {"refId": "A", "datasource": {"uid": "${datasource}"},
             "expr": 'sum by (method) (rate(silhouette_requests_total{code!="0"}[5m]))'},
            {"refId": "B", "datasource": {"uid": "${datasource}"},
             "expr": "histogram_quantile(0.5, sum by (le) (rate("
                     "silhouette_request_duration_seconds_bucket{instance=~\"$i\"}[5m])))"},
        ]}],
}


def problems(dashboard, scrape=SCRAPE):
    return (check_dashboard.check_structure(dashboard) +
            check_dashboard.check_against(dashboard, check_dashboard.parse_scrape(scrape)))


class CheckDashboard(unittest.TestCase):
    def test_a_good_dashboard_passes(self):
        self.assertEqual(problems(DASHBOARD), [])

    def test_the_shipped_dashboard_is_well_formed(self):
        with open(os.path.join(HERE, "silhouette.json"), encoding="utf-8") as f:
            shipped = json.load(f)
        self.assertEqual(check_dashboard.check_structure(shipped), [])
        self.assertGreaterEqual(len(check_dashboard.queries(shipped)), 10)

    def edited(self, edit):
        d = copy.deepcopy(DASHBOARD)
        edit(d)
        return problems(d)

    def assertRefused(self, found, fragment):
        self.assertTrue(any(fragment in p for p in found), f"{fragment!r} not in {found}")

    def test_a_series_the_server_does_not_export(self):
        def edit(d):
            d["panels"][0]["targets"][0]["expr"] = "rate(silhouette_requests_totl[5m])"
        self.assertRefused(self.edited(edit), "silhouette_requests_totl is not a series")

    def test_a_label_the_series_does_not_have(self):
        def edit(d):
            d["panels"][0]["targets"][0]["expr"] = 'rate(silhouette_requests_total{klass="x"}[5m])'
        self.assertRefused(self.edited(edit), "has no label 'klass'")

    def test_an_aggregation_by_a_missing_label(self):
        def edit(d):
            d["panels"][0]["targets"][0]["expr"] = \
                "sum by (stage) (rate(silhouette_requests_total[5m]))"
        self.assertRefused(self.edited(edit), "by (stage)")

    def test_le_outside_a_histogram(self):
        def edit(d):
            d["panels"][0]["targets"][0]["expr"] = "sum by (le) (silhouette_requests_total)"
        self.assertRefused(self.edited(edit), "by (le)")

    def test_duplicate_ids_missing_query_and_data_source(self):
        def edit(d):
            d["panels"].append(copy.deepcopy(d["panels"][0]))
            d["panels"][1]["targets"] = []
            d["panels"][0]["targets"][0]["datasource"] = {"uid": "prometheus"}
        found = self.edited(edit)
        self.assertRefused(found, "id 1 twice")
        self.assertRefused(found, "no query")
        self.assertRefused(found, "datasource is not ${datasource}")

    def test_broken_json_fails_the_command(self):
        path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"broken_{os.getpid()}.json")
        with open(path, "w", encoding="utf-8") as f:
            f.write('{"title": ')
        try:
            self.assertEqual(check_dashboard.main([path]), 1)
        finally:
            os.remove(path)


if __name__ == "__main__":
    unittest.main()
