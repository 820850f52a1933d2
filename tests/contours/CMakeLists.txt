# tests for contours
