#pragma once
// Pose normalisation by least-squares MDS (paper §4.2, T4; Elad and Kimmel 2003): the skeleton's
// nodes are embedded in R^3 so that Euclidean distances match skeletal geodesics, which spreads
// the branches out. Iterative majorisation (SMACOF) started from the original 3D positions keeps
// the spatial ordering (handedness) of the branches, which T4 relies on to catch symmetry flips.

#include <Eigen/Core>

namespace evbatch {

struct MdsOptions {
  int max_iterations = 300;                   // SMACOF iteration cap
  double relative_stress_tolerance = 1e-6;    // stop when (stress_prev - stress) / stress_prev < this
  // Divide the embedding by the largest target distance so that models of different size embed
  // at the same scale (a horse and a cat otherwise never pass T4). Unitless afterwards.
  bool normalise_size = true;

  // Throws std::invalid_argument ("mds: <field> ...") for a negative iteration cap or a
  // tolerance that is not finite and >= 0.
  void validate() const;
};

struct MdsResult {
  Eigen::Matrix3Xd positions;  // one column per input point, centred at the origin
  int iterations = 0;
  bool converged = false;
  // Normalised stress sqrt(sum (d_ij - delta_ij)^2 / sum delta_ij^2), at the start and the end.
  double initial_stress = 0.0;
  double final_stress = 0.0;
  double scale = 1.0;  // the factor the result was divided by (1 when not normalised)
};

// target_distance: symmetric, finite, non-negative n x n; initial: 3 x n starting positions.
// Throws std::invalid_argument on size mismatch or non-finite input.
[[nodiscard]] MdsResult mds_embedding(const Eigen::MatrixXd& target_distance,
                                      const Eigen::Matrix3Xd& initial, const MdsOptions& options = {});

}  // namespace evbatch
