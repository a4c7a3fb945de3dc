// The DVF step's forecast through a model of the arm's servo (control/servo_model.hpp): the
// instant forecast past the servo's delay, and the reference's velocity fed forward through
// the servo's inverse, against a reference whose velocity is a closed-form function of time
// and against the servo's own frequency response; and the fixed source's reference at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <new>

#include "dvf_rt/control/servo_model.hpp"
#include "dvf_rt/control/step.hpp"

using namespace dvf_rt;

namespace {

// g_d the identity, V_d(t) = a sin(W t) (spatial): its derivatives are known in closed form.
class SineSource final : public ReferenceSource {
 public:
  SineSource(const Vec6& a, double W) : a_(a), W_(W) {}
  const Reference& reference(const SE3&, double t) noexcept override {
    out_.V_d = a_ * std::sin(W_ * t);
    return out_;
  }

 private:
  Vec6 a_;
  double W_;
  Reference out_;
};

}  // namespace

TEST(ServoModel, ItsInverseUndoesTheServosResponseToSecondOrder) {
  // |F H (1 + s lead_1 + s^2 lead_2)| at s = iW is 1 + O((W/w)^3) for the simulated arm's
  // servo, H = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2), F = 1 / (1 + s / w_c).
  ServoModelConfig c;
  c.bandwidth = 20.0;
  c.filter_cutoff = 50.0;
  const ServoLead lead = servo_lead(c);
  const double w = 2 * M_PI * c.bandwidth, wc = 2 * M_PI * c.filter_cutoff;
  for (double zeta : {0.7, 1.0}) {
    for (double W : {5.0, 20.0}) {
      const std::complex<double> s(0.0, W);
      const auto H = (2.0 * zeta * w * s + w * w) / (s * s + 2.0 * zeta * w * s + w * w);
      const auto F = 1.0 / (1.0 + s / wc);
      const auto inverse = 1.0 + s * lead.lead_1 + s * s * lead.lead_2;
      const double r = std::max(W / w, W / wc);
      EXPECT_LT(std::abs(F * H * inverse - 1.0), 4.0 * r * r * r) << zeta << " " << W;
      EXPECT_GT(std::abs(F * H - 1.0), 8.0 * std::abs(F * H * inverse - 1.0)) << W;
    }
  }
  EXPECT_FALSE(servo_lead(ServoModelConfig{}).any());
}

TEST(ServoModel, ABadModelIsRefusedNamingTheField) {
  ServoModelConfig c;
  c.delay = -0.001;
  EXPECT_THROW(check_servo_model_config(c, "m"), std::invalid_argument);
  c = ServoModelConfig{};
  c.bandwidth = std::nan("");
  try {
    check_servo_model_config(c, "m");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m.bandwidth"), std::string::npos) << e.what();
  }
}

TEST(DvfStep, WithAServoModelItForecastsPastTheDelayAndFeedsForwardThroughTheInverse) {
  Vec6 a;
  a << 0.1, -0.2, 0.05, 0.02, -0.01, 0.03;
  const double W = 20.0, T = 0.001, t = 0.37;
  SineSource source(a, W);
  ControllerConfig law;  // dft
  law.v_max = law.w_max = law.a_max = law.alpha_max = 0.0;
  StepTiming timing{T, 0.002, {}};
  timing.servo.bandwidth = 20.0;
  timing.servo.delay = 0.003;
  timing.servo.filter_cutoff = 80.0;
  const ServoLead lead = servo_lead(timing.servo);
  DvfStep step(source, law, timing);
  const StepOutput& out = step.update(t, SE3{}, Vec6::Zero(), Vec6::Zero());
  const double t_ref = t + 0.002 + 0.003 + 0.5 * T;
  EXPECT_DOUBLE_EQ(out.t_ref, t_ref);
  // At the identity the body feed-forward is V_d itself: V_d + lead_1 dV_d/dt + lead_2 d2V_d/dt2.
  const Vec6 expected = a * (std::sin(W * t_ref) + lead.lead_1 * W * std::cos(W * t_ref) -
                             lead.lead_2 * W * W * std::sin(W * t_ref));
  const double lead_size = (lead.lead_1 * W + lead.lead_2 * W * W) * a.norm();
  // the central differences over T err by (W T)^2 / 6 of the lead
  EXPECT_LT((out.law.terms.V_ff - expected).norm(), 1e-3 * lead_size);
  const double lead_here = (expected - a * std::sin(W * t_ref)).norm();
  EXPECT_GT(lead_here, 0.1 * lead_size);  // the instant is not one where the lead vanishes
  EXPECT_GT((out.law.terms.V_ff - a * std::sin(W * t_ref)).norm(), 0.9 * lead_here);
  // The reference kept is the source's own, at t_ref.
  EXPECT_LT((out.reference.V_d - a * std::sin(W * t_ref)).norm(), 1e-15);

  // Without a model: V_d at t + delay + T/2, as for the proxy.
  DvfStep plain(source, law, {T, 0.002, {}});
  const StepOutput& p = plain.update(t, SE3{}, Vec6::Zero(), Vec6::Zero());
  EXPECT_DOUBLE_EQ(p.t_ref, t + 0.002 + 0.5 * T);
  EXPECT_LT((p.law.terms.V_ff - a * std::sin(W * p.t_ref)).norm(), 1e-15);
}

TEST(FixedSource, ItsReferenceIsAtRestWhateverMemoryItIsBuiltIn) {
  // Built in memory full of NaN bits: a V_d left uninitialised would be NaN (it was, once).
  alignas(FixedSource) unsigned char buffer[sizeof(FixedSource)];
  std::memset(buffer, 0xff, sizeof(buffer));
  FixedSource* source = new (buffer) FixedSource(SE3{});
  EXPECT_TRUE(source->reference(SE3{}, 0.0).V_d.isZero(0.0));
  source->~FixedSource();
}
