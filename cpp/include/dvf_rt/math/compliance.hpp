// Compliance of the virtual fixture from allowable motion screws (paper eqs. 16-18, Table 1).
//
// A screw is a 6-vector S = (psi, q), rotation first. Unless a function says otherwise, screws
// are expressed in the inertial (spatial) frame. The compliance C = sum_i c_i S_i S_i^T maps a
// wrench F = (m, f) to a twist; it is symmetric PSD and its range is the span of the screws.
#pragma once

#include <Eigen/Core>
#include <string>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Up to six screws with their compliances, stored by value (no allocation): the per-cycle
// screw set of a moving constraint is rebuilt inside the real-time loop.
struct ScrewSet {
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();  // columns 0..size-1
  Vec6 c = Vec6::Zero();                                                // compliances c_i > 0
  int size = 0;

  // Appends a screw; asserts capacity (a programmer error, never input-dependent).
  void push(const Vec6& screw, double compliance);
  Vec6 screw(int i) const { return S.col(i); }
};

// Validated screw set from rows of S (m x 6) and compliances c (m), at set-up: throws
// std::invalid_argument naming `where` for m outside 1..6, a zero or non-finite screw,
// c_i <= 0, or (when require_independent) linearly dependent screws.
ScrewSet make_screw_set(const Eigen::Ref<const Eigen::MatrixXd>& S,
                        const Eigen::Ref<const Eigen::VectorXd>& c, bool require_independent,
                        const std::string& where);

// C = sum_i c_i S_i S_i^T, eq. 16.
Mat6 compliance(const ScrewSet& set);

// Change of frame, eq. 18 as corrected in MATH.md: with dX^a = Ad_g dX^b (g takes b-coordinates
// to a-coordinates), F^b = Ad_g^T F^a and C^a = Ad_g C^b Ad_g^T.
Mat6 compliance_change_frame(const Mat6& C_b, const SE3& g_ab);

// Numerical rank of a compliance or of a stack of screws: singular values above
// tol * (largest singular value).
int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& M, double tol = 1e-9);

// Orthonormal basis (columns) of the allowable twists, range(C), and of the constrained
// wrenches, null(C): a wrench in null(C) produces no twist.
Eigen::MatrixXd allowable_subspace(const Mat6& C, double tol = 1e-9);
Eigen::MatrixXd constrained_subspace(const Mat6& C, double tol = 1e-9);

// Combining primitives, redundancy removed, as orthonormal bases (columns):
// the intersection of the spans of A and B (motions allowed by both) and their sum.
Eigen::MatrixXd screw_intersection(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B, double tol = 1e-9);
Eigen::MatrixXd screw_sum(const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::MatrixXd>& B, double tol = 1e-9);

// A screw scaled to unit length: |psi| = 1 when it has a rotation, else |q| = 1. Zero stays
// zero (the caller decides what an empty direction means).
Vec6 unit_screw(const Vec6& S);

// A spatial screw scaled to unit length at the point of g: the point g.p moves at unit speed
// under it, or, when it does not move (a rotation about an axis through it), the rotation has
// unit rate. This is the scale at which a wrench applied at the tool meets the screw.
Vec6 unit_screw_at(const Vec6& S, const SE3& g);

// ---- Primitives (Table 1), spatial frame ---------------------------------------------------
// Below this norm (eq. 11) a primitive's screw counts as zero: g^-1 g is the identity only to
// round-off.
constexpr double kZeroScrew = 1e-12;

// Fixed configuration: S = log(g_d^-1 g), the only motion is along the error screw.
// Empty when g = g_d (nothing may move).
ScrewSet screws_fixed_configuration(const SE3& g_d, const SE3& g, double c);
// Trajectory tracking: S_1 = g_d' g_d^-1 = V_d and S_2 = log(g_d^-1 g), as unit screws; a zero
// screw is dropped and S_2 is dropped when it is parallel to S_1 (redundancy removed).
ScrewSet screws_trajectory_tracking(const Vec6& V_d, const SE3& g_d, const SE3& g, double c1,
                                    double c2);
// Rotation about a line through r with direction s: S = (s, r x s).
Vec6 screw_rotation_about_line(const Vec3& s, const Vec3& r);
// Pure translation along d: S = (0, d).
Vec6 screw_translation(const Vec3& d);

// Move on a plane spanned by v1, v2 (through r) with roll about its normal:
// (0, v1), (0, v2), (n, r x n) with n = v1 x v2 / |v1 x v2|.
ScrewSet screws_plane(const Vec3& v1, const Vec3& v2, const Vec3& r, double c_translation,
                      double c_rotation);
// The sphere experiment (and any surface with free roll): with r_x, r_y, r_z the axes of g_d
// and p_d its origin, S1 = (0, r_x), S2 = (0, r_y), S3 = (r_z, p_d x r_z).
ScrewSet screws_surface(const SE3& g_d, double c_translation, double c_rotation);
// The same, written over *out in place (the real-time path: no 6x6 set built and copied).
void screws_surface(const SE3& g_d, double c_translation, double c_rotation, ScrewSet* out);
// Stay on a line through r with direction s: slide along it, optionally roll about it.
ScrewSet screws_line(const Vec3& s, const Vec3& r, bool allow_roll, double c_translation,
                     double c_rotation);
// Remote centre of motion at `center`: pivot about three axes through it, insert along `shaft`.
ScrewSet screws_remote_center(const Vec3& center, const Vec3& shaft, double c_translation,
                              double c_rotation);

}  // namespace dvf_rt
