# tests for descriptors
