// The per-class eigenspace of Eigen-CSS features (Stiene 2006 sec. 3, steps 1-7): the
// class's positive feature vectors, centred, stacked as columns of X; the SVD
// X = U W V^T (Eigen); the columns of U with non-zero singular values form the basis;
// a feature is projected as u = U^T (x - centre). One space per class, which is the
// paper's change to Drew et al. Immutable after Fit: Project() is thread-safe.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/descriptors/descriptor_kind.h"

namespace silhouette {

class EigenCssSpace {
 public:
  // Step 2 reads "subtract from each vector x its mean value x-bar"; the text allows two
  // readings (../shared/REFERENCE.md B). Stored as integers: never renumber.
  enum class Centring : int {
    // Each vector minus the mean of its own entries (x-bar_i per column, as the
    // paper's X = [x_1 - x-bar_1, ...] is written).
    kPerVectorMean = 0,
    // Each vector minus the class mean vector (classic PCA).
    kClassMean = 1,
  };

  struct Params {
    Centring centring = Centring::kPerVectorMean;
    // Keep at most this many basis vectors (Fig. 8 studies 1..200); 0 = all with a
    // non-zero singular value, as the paper's classifier c3.
    int max_basis_vectors = 0;
    // A singular value counts as zero below this fraction of the largest.
    double relative_rank_tolerance = 1e-9;
    Status Validate() const;
  };

  // InvalidArgument when fewer than 2 vectors, sizes differ, or values are not finite.
  static Result<EigenCssSpace> Fit(const std::vector<FeatureVector>& positives,
                                   const Params& params);
  // Rebuilds a stored space. InvalidArgument when the sizes disagree.
  static Result<EigenCssSpace> FromParts(Centring centring, Eigen::MatrixXd basis,
                                         Eigen::VectorXd class_mean,
                                         Eigen::VectorXd singular_values);

  // u = U^T (x - centre(x)); size basis_size(). Requires x.size() == input_dimension().
  Eigen::VectorXd Project(const FeatureVector& x) const;

  int input_dimension() const { return static_cast<int>(basis_.rows()); }
  int basis_size() const { return static_cast<int>(basis_.cols()); }
  Centring centring() const { return centring_; }
  const Eigen::MatrixXd& basis() const { return basis_; }                      // U, d x k
  const Eigen::VectorXd& class_mean() const { return class_mean_; }            // used by kClassMean
  const Eigen::VectorXd& singular_values() const { return singular_values_; }  // k

 private:
  EigenCssSpace() = default;
  Centring centring_ = Centring::kPerVectorMean;
  Eigen::MatrixXd basis_;
  Eigen::VectorXd class_mean_;
  Eigen::VectorXd singular_values_;
};

}  // namespace silhouette
