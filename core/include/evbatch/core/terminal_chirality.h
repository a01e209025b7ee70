#pragma once
// A handedness sign per skeleton terminal that survives articulation. Electors voting is
// intrinsic apart from T4, and T4 tells a reflection only where the feature nodes span 3D: a
// standing person's head, hands, feet and two junctions lie close to one plane, where a
// left/right mirror is a half turn about the vertical axis and fits as well as the true answer.
// What does tell left from right is how a limb ends: a foot leaves its leg forwards. For a
// terminal at the end of a branch (the chain of degree-2 nodes up to the next junction) this is
//     chirality = det[t, l, b]
// of unit vectors t (tip into the branch, over its first tip_fraction of the branch's length),
// l (tip to the junction) and b (junction into the branch, over its last root_fraction). A left
// and a right foot point the same way along the same kind of leg, and their branches leave the
// pelvis to opposite sides, so their signs differ, in any pose where the feet do not turn or
// the legs cross. Mirroring the model flips every sign; rotating, scaling or bending it
// elsewhere does not.

#include <Eigen/Core>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct TerminalChiralityOptions {
  // Share of the branch's skeletal length from the tip that gives the tip direction t
  // (dimensionless, in (0, 1]). A foot's first 5% is the sole.
  double tip_fraction = 0.05;
  // Share of the branch's length from its junction that gives the leaving direction b
  // (dimensionless, in (0, 1]).
  double root_fraction = 0.1;
  // Throws std::invalid_argument naming the field for a value outside (0, 1].
  void validate() const;
};

// One value in [-1, 1] per feature node, in feature order (features.size() values); 0 for
// junctions, for terminals whose branch has no junction (an isolated chain) or where a direction
// is zero. When `leaving` is given it receives b per feature (3 x features.size(), model
// coordinates; zero where there is no junction or for junctions): the direction in which the
// branch leaves its junction, which a limb's pose hardly changes (an arm leaves the shoulders
// sideways whether it hangs or is raised). Throws std::invalid_argument on invalid options or a
// feature index out of range.
[[nodiscard]] std::vector<double> terminal_chirality(const SkeletonGraph& skeleton,
                                                     const FeatureNodes& features,
                                                     const TerminalChiralityOptions& options = {},
                                                     Eigen::Matrix3Xd* leaving = nullptr);

}  // namespace evbatch
