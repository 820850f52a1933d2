# tests for descriptors
silhouette_test(descriptors_test
  SOURCES eigen_css_test.cc eigen_css_space_test.cc descriptor_kind_test.cc
          geometric_hu_test.cc border_signature_test.cc
  DEPS silhouette_descriptors opencv_imgproc opencv_imgcodecs)
silhouette_test(shape_context_test
  SOURCES shape_context_test.cc
  DEPS silhouette_shape_context opencv_imgproc opencv_imgcodecs)

# Region-moment descriptors (Zernike, ART) and their shared disk grid.
silhouette_test(moments_test
  SOURCES zernike_test.cc art_test.cc disk_basis_test.cc
  DEPS silhouette_descriptors opencv_imgproc opencv_imgcodecs)
