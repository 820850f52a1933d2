# tests for scan: organizer and the file readers/writers (fixtures are written to a
# temporary directory; real files are read from SILHOUETTE_SHARED_DATA).
silhouette_test(scan_test
  SOURCES organizer_test.cc threedtk_reader_test.cc pcd_reader_test.cc ply_reader_test.cc
          kitti_reader_test.cc scan_reader_test.cc ring_organizer_test.cc
          ring_readers_test.cc argoverse_ring_test.cc
  DEPS silhouette_scan)
target_include_directories(scan_test PRIVATE ${LZF_INCLUDE_DIR})
