# tests for range_image
