# tests for classify
