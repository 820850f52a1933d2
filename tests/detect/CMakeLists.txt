# tests for detect
