#include "dvf_rt/math/compliance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace dvf_rt {

void ScrewSet::push(const Vec6& screw, double compliance) {
  assert(size < 6 && "ScrewSet holds at most six screws");
  S.col(size) = screw;
  c(size) = compliance;
  ++size;
}

ScrewSet make_screw_set(const Eigen::Ref<const Eigen::MatrixXd>& S,
                        const Eigen::Ref<const Eigen::VectorXd>& c, bool require_independent,
                        const std::string& where) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(where + ": " + what);
  };
  if (S.cols() != 6) fail("S must have 6 columns (psi, q), got " + std::to_string(S.cols()));
  if (S.rows() < 1 || S.rows() > 6) {
    fail("expected 1 to 6 screws, got " + std::to_string(S.rows()));
  }
  if (c.size() != S.rows()) {
    fail("c has " + std::to_string(c.size()) + " entries for " + std::to_string(S.rows()) +
         " screws");
  }
  ScrewSet set;
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    const std::string at = "S[" + std::to_string(i) + "]";
    if (!S.row(i).allFinite()) fail(at + " is not finite");
    if (S.row(i).norm() == 0.0) fail(at + " is zero; expected a non-zero screw");
    if (!(std::isfinite(c(i)) && c(i) > 0.0)) {
      fail("c[" + std::to_string(i) + "] = " + std::to_string(c(i)) + "; expected c_i > 0");
    }
    set.push(S.row(i).transpose(), c(i));
  }
  if (require_independent) {
    const int r = numerical_rank(S.transpose());
    if (r < S.rows()) {
      fail("the screws are linearly dependent (rank " + std::to_string(r) + " of " +
           std::to_string(S.rows()) + "); expected independent screws");
    }
  }
  return set;
}

Mat6 compliance(const ScrewSet& set) {
  Mat6 C = Mat6::Zero();
  for (int i = 0; i < set.size; ++i) {
    // Outer product first, then the scale: S_i S_j == S_j S_i keeps C exactly symmetric.
    const Mat6 outer = set.S.col(i) * set.S.col(i).transpose();
    C += set.c(i) * outer;
  }
  return C;
}

Mat6 compliance_change_frame(const Mat6& C_b, const SE3& g_ab) {
  const Mat6 Ad = adjoint(g_ab);
  return Ad * C_b * Ad.transpose();
}

int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& M, double tol) {
  if (M.size() == 0) return 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || s(0) == 0.0) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) r += s(i) > tol * s(0) ? 1 : 0;
  return r;
}

namespace {

// Left singular vectors of M split at its numerical rank: the first `rank` span range(M).
Eigen::MatrixXd range_basis(const Eigen::Ref<const Eigen::MatrixXd>& M, double tol, bool range) {
  const Eigen::Index n = M.rows();
  if (M.cols() == 0) return range ? Eigen::MatrixXd(n, 0) : Eigen::MatrixXd::Identity(n, n);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU);
  const int r = numerical_rank(M, tol);
  return range ? Eigen::MatrixXd(svd.matrixU().leftCols(r))
               : Eigen::MatrixXd(svd.matrixU().rightCols(n - r));
}

}  // namespace

Eigen::MatrixXd allowable_subspace(const Mat6& C, double tol) { return range_basis(C, tol, true); }

Eigen::MatrixXd constrained_subspace(const Mat6& C, double tol) {
  return range_basis(C, tol, false);
}

Eigen::MatrixXd screw_intersection(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B, double tol) {
  // x = QA y lies in span(B) iff its component outside span(B) vanishes:
  // (I - QB QB^T) QA y = 0; the intersection is QA times that null space.
  const Eigen::MatrixXd QA = range_basis(A, tol, true);
  const Eigen::MatrixXd QB = range_basis(B, tol, true);
  if (QA.cols() == 0 || QB.cols() == 0) return Eigen::MatrixXd(A.rows(), 0);
  const Eigen::MatrixXd outside =
      (Eigen::MatrixXd::Identity(A.rows(), A.rows()) - QB * QB.transpose()) * QA;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(outside, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  int k = 0;  // directions of QA with no component outside span(B)
  for (Eigen::Index i = 0; i < QA.cols(); ++i) k += (i >= s.size() || s(i) <= tol) ? 1 : 0;
  return QA * svd.matrixV().rightCols(k);
}

Eigen::MatrixXd screw_sum(const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::MatrixXd>& B, double tol) {
  Eigen::MatrixXd AB(A.rows(), A.cols() + B.cols());
  AB << A, B;
  return range_basis(AB, tol, true);
}

Vec6 unit_screw(const Vec6& S) {
  const double w = S.head<3>().norm();
  if (w > 0.0) return S / w;
  const double v = S.tail<3>().norm();
  return v > 0.0 ? Vec6(S / v) : S;
}

Vec6 unit_screw_at(const Vec6& S, const SE3& g) {
  const Vec3 w = S.head<3>();
  const double v = (S.tail<3>() + w.cross(g.p)).norm();  // velocity of the point g.p
  if (v > 1e-12 * std::max(1.0, w.norm())) return S / v;
  const double n = w.norm();
  return n > 0.0 ? Vec6(S / n) : S;
}

Vec6 screw_rotation_about_line(const Vec3& s, const Vec3& r) {
  Vec6 S;
  S << s, r.cross(s);
  return S;
}

Vec6 screw_translation(const Vec3& d) {
  Vec6 S;
  S << Vec3::Zero(), d;
  return S;
}

ScrewSet screws_fixed_configuration(const SE3& g_d, const SE3& g, double c) {
  ScrewSet set;
  const Vec6 S = se3_log(g_d.inverse() * g);
  if (se3_norm(S) > kZeroScrew) set.push(unit_screw(S), c);
  return set;
}

ScrewSet screws_trajectory_tracking(const Vec6& V_d, const SE3& g_d, const SE3& g, double c1,
                                    double c2) {
  ScrewSet set;
  const Vec6 S1 = unit_screw(V_d);
  const Vec6 log_e = se3_log(g_d.inverse() * g);
  const Vec6 S2 = unit_screw(log_e);
  if (se3_norm(V_d) > kZeroScrew) set.push(S1, c1);
  // Unit screws of one convention are parallel exactly when equal up to sign.
  const bool parallel = set.size == 1 && std::min((S1 - S2).norm(), (S1 + S2).norm()) < 1e-9;
  if (se3_norm(log_e) > kZeroScrew && !parallel) set.push(S2, c2);
  return set;
}

ScrewSet screws_plane(const Vec3& v1, const Vec3& v2, const Vec3& r, double c_translation,
                      double c_rotation) {
  ScrewSet set;
  set.push(screw_translation(v1), c_translation);
  set.push(screw_translation(v2), c_translation);
  set.push(screw_rotation_about_line(v1.cross(v2).normalized(), r), c_rotation);
  return set;
}

ScrewSet screws_surface(const SE3& g_d, double c_translation, double c_rotation) {
  ScrewSet set;
  screws_surface(g_d, c_translation, c_rotation, &set);
  return set;
}

void screws_surface(const SE3& g_d, double c_translation, double c_rotation, ScrewSet* out) {
  out->S.block<3, 2>(0, 0).setZero();
  out->S.block<3, 2>(3, 0) = g_d.R.leftCols<2>();
  out->S.block<3, 1>(0, 2) = g_d.R.col(2);
  out->S.block<3, 1>(3, 2) = g_d.p.cross(g_d.R.col(2));
  out->c.head<3>() << c_translation, c_translation, c_rotation;
  out->size = 3;
}

ScrewSet screws_line(const Vec3& s, const Vec3& r, bool allow_roll, double c_translation,
                     double c_rotation) {
  const Vec3 u = s.normalized();
  ScrewSet set;
  set.push(screw_translation(u), c_translation);
  if (allow_roll) set.push(screw_rotation_about_line(u, r), c_rotation);
  return set;
}

ScrewSet screws_remote_center(const Vec3& center, const Vec3& shaft, double c_translation,
                              double c_rotation) {
  ScrewSet set;
  for (int i = 0; i < 3; ++i)
    set.push(screw_rotation_about_line(Vec3::Unit(i), center), c_rotation);
  set.push(screw_translation(shaft.normalized()), c_translation);
  return set;
}

}  // namespace dvf_rt
