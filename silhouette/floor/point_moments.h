// Running sums of 3D points for least-squares plane fits: count, sum and sum of outer
// products, from which the centroid and the scatter matrix follow; the plane's normal
// is the scatter's eigenvector of the smallest eigenvalue. Sums of two sets add, so a
// region's fit follows from its tiles' without revisiting their points. A plain value.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <optional>

namespace silhouette {

struct PointMoments {
  double count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();

  void Add(const Eigen::Vector3d& p) {
    count += 1;
    sum += p;
    outer.noalias() += p * p.transpose();
  }
  void Add(const PointMoments& o) {
    count += o.count;
    sum += o.sum;
    outer += o.outer;
  }

  // The least-squares plane through the points: centroid, unit normal, and the scatter's
  // eigenvalues (ascending: variance across the plane, then the two within it) and
  // eigenvectors (columns, same order). nullopt for fewer than 3 points or a failed
  // decomposition.
  struct Fit {
    Eigen::Vector3d centroid;
    Eigen::Vector3d normal;
    Eigen::Vector3d variances;
    Eigen::Matrix3d axes;
  };
  std::optional<Fit> PlaneFit() const {
    if (count < 3) return std::nullopt;
    Fit f;
    f.centroid = sum / count;
    const Eigen::Matrix3d scatter = outer / count - f.centroid * f.centroid.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
    if (solver.info() != Eigen::Success) return std::nullopt;
    f.variances = solver.eigenvalues().cwiseMax(0.0);
    f.axes = solver.eigenvectors();
    f.normal = f.axes.col(0).normalized();
    return f;
  }
};

}  // namespace silhouette
