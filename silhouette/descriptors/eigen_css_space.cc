#include "silhouette/descriptors/eigen_css_space.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace silhouette {
namespace {

bool ValidCentring(EigenCssSpace::Centring c) {
  return c == EigenCssSpace::Centring::kPerVectorMean || c == EigenCssSpace::Centring::kClassMean;
}

}  // namespace

Status EigenCssSpace::Params::Validate() const {
  if (!ValidCentring(centring)) {
    return Status::InvalidArgument("eigenspace.centring: unknown value " +
                                   std::to_string(static_cast<int>(centring)));
  }
  if (max_basis_vectors < 0) {
    return Status::InvalidArgument("eigenspace.max_basis_vectors: must be >= 0, got " +
                                   std::to_string(max_basis_vectors));
  }
  if (!std::isfinite(relative_rank_tolerance) || relative_rank_tolerance < 0 ||
      relative_rank_tolerance >= 1) {
    return Status::InvalidArgument("eigenspace.relative_rank_tolerance: must be in [0, 1)");
  }
  return Status::Ok();
}

Result<EigenCssSpace> EigenCssSpace::Fit(const std::vector<FeatureVector>& positives,
                                         const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  const int n = static_cast<int>(positives.size());
  if (n < 2) {
    return Status::InvalidArgument("positives: an eigenspace needs at least 2 vectors, got " +
                                   std::to_string(n));
  }
  const Eigen::Index d = positives[0].size();
  if (d == 0) return Status::InvalidArgument("positives[0]: empty vector");
  for (int i = 0; i < n; ++i) {
    if (positives[i].size() != d) {
      return Status::InvalidArgument("positives[" + std::to_string(i) + "]: size " +
                                     std::to_string(positives[i].size()) + ", expected " +
                                     std::to_string(d));
    }
    if (!positives[i].allFinite()) {
      return Status::InvalidArgument("positives[" + std::to_string(i) + "]: not finite");
    }
  }

  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const FeatureVector& x : positives) mean += x;
  mean /= n;

  // Steps 2-3: X = [x_1 - centre_1, ..., x_n - centre_n], d x n.
  Eigen::MatrixXd centred(d, n);
  for (int i = 0; i < n; ++i) {
    if (params.centring == Centring::kPerVectorMean) {
      centred.col(i) = positives[i].array() - positives[i].mean();
    } else {
      centred.col(i) = positives[i] - mean;
    }
  }

  // Step 4: X = U W V^T; only U is needed (thin: d x min(d, n)).
  Eigen::BDCSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinU);
  const Eigen::VectorXd& w = svd.singularValues();
  // Step 5: the columns with a non-zero singular value (relative to the largest, since
  // the zero ones come out as round-off: class-mean centring always loses one).
  int rank = 0;
  const double largest = w.size() > 0 ? w(0) : 0.0;
  while (rank < w.size() && largest > 0 && w(rank) > params.relative_rank_tolerance * largest) {
    ++rank;
  }
  if (rank == 0) {
    return Status::FailedPrecondition("positives: all " + std::to_string(n) +
                                      " centred vectors are zero, the eigenspace is empty");
  }
  const int k = params.max_basis_vectors > 0 ? std::min(rank, params.max_basis_vectors) : rank;

  EigenCssSpace space;
  space.centring_ = params.centring;
  space.basis_ = svd.matrixU().leftCols(k);
  space.class_mean_ = std::move(mean);
  space.singular_values_ = w.head(k);
  return space;
}

Result<EigenCssSpace> EigenCssSpace::FromParts(Centring centring, Eigen::MatrixXd basis,
                                               Eigen::VectorXd class_mean,
                                               Eigen::VectorXd singular_values) {
  if (!ValidCentring(centring)) {
    return Status::InvalidArgument("eigenspace.centring: unknown value " +
                                   std::to_string(static_cast<int>(centring)));
  }
  if (basis.rows() == 0 || basis.cols() == 0) {
    return Status::InvalidArgument("eigenspace.basis: empty");
  }
  if (class_mean.size() != basis.rows()) {
    return Status::InvalidArgument("eigenspace.class_mean: size " +
                                   std::to_string(class_mean.size()) + ", basis has " +
                                   std::to_string(basis.rows()) + " rows");
  }
  if (singular_values.size() != basis.cols()) {
    return Status::InvalidArgument("eigenspace.singular_values: size " +
                                   std::to_string(singular_values.size()) + ", basis has " +
                                   std::to_string(basis.cols()) + " columns");
  }
  if (!basis.allFinite() || !class_mean.allFinite() || !singular_values.allFinite()) {
    return Status::InvalidArgument("eigenspace: values not finite");
  }
  EigenCssSpace space;
  space.centring_ = centring;
  space.basis_ = std::move(basis);
  space.class_mean_ = std::move(class_mean);
  space.singular_values_ = std::move(singular_values);
  return space;
}

Eigen::VectorXd EigenCssSpace::Project(const FeatureVector& x) const {
  // A wrong size is the caller's bug (REQUIRES); answer the origin rather than read
  // out of bounds.
  if (x.size() != basis_.rows()) return Eigen::VectorXd::Zero(basis_.cols());
  if (centring_ == Centring::kPerVectorMean) {
    return basis_.transpose() * (x.array() - x.mean()).matrix();
  }
  return basis_.transpose() * (x - class_mean_);
}

}  // namespace silhouette
