# tests for scan
