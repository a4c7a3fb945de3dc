// Validation of configuration and input at set-up time: the second error tier.
// Each check throws std::invalid_argument (ValueError in Python) with a message naming
// where the value came from, what is wrong with it and what was expected. Code inside the
// real-time loop never calls these; it reports a status instead.
#pragma once

#include <Eigen/Core>
#include <string>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Largest deviation |R^T R - I|_max and |det R - 1| accepted for a rotation. Poses that
// drift less than this are used as given (se3.hpp formulas degrade gracefully); larger
// drift is rejected rather than silently re-orthonormalised. so3_project() is there for
// callers that want to repair a matrix explicitly.
constexpr double kRotationTolerance = 1e-6;

// Throws std::invalid_argument(what) unless ok.
void require(bool ok, const std::string& what);
// Throws unless every entry of M is finite. `where` names the argument, e.g. "so3_log: R".
void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& where);
// Throws unless R is finite and a rotation within kRotationTolerance.
void check_rotation(const Mat3& R, const std::string& where);
// Throws unless g is a finite homogeneous matrix: a rotation block and last row 0 0 0 1,
// both within kRotationTolerance.
void check_pose(const Mat4& g, const std::string& where);

}  // namespace dvf_rt
