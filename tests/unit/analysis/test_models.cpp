// Constitutive models against hand-derived values, and the registry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/models.hpp"

namespace granrheo::analysis {
namespace {

using std::numbers::pi;

// The protocol at the given phases theta = omega t only (deliberately coarse sampling: gamma_E
// must come out exact through the inserted turning points).
Series at_phases(const Protocol& p, std::initializer_list<double> thetas) {
  Series s{p, {}, {}, {}, {}};
  for (double th : thetas) {
    const double t = th / p.omega();
    s.t.push_back(t);
    s.gamma.push_back(p.strain(t));
    s.gamma_dot.push_back(p.strain_rate(t));
    s.S.push_back(0.0);
  }
  return s;
}

// gamma0 = 1, gamma_c = 0.06, G = 0.02, eta = 0.06. With c = acos(0.97):
//   th = c          first rise, gamma = 0.03 < gamma_c:     gamma_E = 0.03, elastic
//   th = pi/2       gamma = 1, yielded, gamma_dot = w:       S = G gamma_c + eta w
//   th = pi + c     after the reversal at gamma = 2, gamma = 1.97: gamma_E = 0.06 - 0.03, elastic
//   th = 3pi/2      yielded the other way, gamma_dot = -w:   S = -G gamma_c - eta w
//   th = 2pi + c    after the reversal at gamma = 0, gamma = 0.03: gamma_E = -0.06 + 0.03
const double c = std::acos(0.97);
const Protocol protocol = Protocol::oscillatory(1.0, 0.01);
const double expected_ge[5] = {0.03, 0.06, 0.03, -0.06, -0.03};

TEST(Models, ElasticStrainThroughReversals) {
  const Series s = at_phases(protocol, {c, pi / 2, pi + c, 1.5 * pi, 2 * pi + c});
  const std::vector<double> ge = elastic_strain(s, 0.06);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(ge[i], expected_ge[i], 1e-14) << i;
}

TEST(Models, ElasticBinghamHandValues) {
  const ElasticBingham m{};  // G = 0.02, eta = 0.06, gamma_c = 0.06
  const double w = protocol.omega();
  const std::vector<double> S =
      m.stress(at_phases(protocol, {c, pi / 2, pi + c, 1.5 * pi, 2 * pi + c}));
  EXPECT_NEAR(S[0], 0.02 * 0.03, 1e-15);              // paper eq. (9), elastic branch
  EXPECT_NEAR(S[1], 0.02 * 0.06 + 0.06 * w, 1e-15);   // yielded: G gamma_c + eta gamma_dot
  EXPECT_NEAR(S[2], 0.02 * 0.03, 1e-15);              // recovered, elastic again
  EXPECT_NEAR(S[3], -0.02 * 0.06 - 0.06 * w, 1e-15);  // yielded in the negative direction
  EXPECT_NEAR(S[4], -0.02 * 0.03, 1e-15);
}

// Paper eq. (16): the same gamma_E plus eta' sgn(gamma_dot)|gamma_dot|^(2/5) at every point;
// gamma_dot = w sin(th): sin c = sqrt(1 - 0.97^2) on the rise, -sin c after the reversal.
TEST(Models, OtsukiHayakawaHandValues) {
  const OtsukiHayakawa m{};  // G = 0.02, eta' = 0.06, gamma_c = 0.06, p = 0.4
  const double w = protocol.omega(), sc = std::sqrt(1.0 - 0.97 * 0.97);
  const std::vector<double> S =
      m.stress(at_phases(protocol, {c, pi / 2, pi + c, 1.5 * pi, 2 * pi + c}));
  const double visc[5] = {std::pow(w * sc, 0.4), std::pow(w, 0.4), -std::pow(w * sc, 0.4),
                          -std::pow(w, 0.4), std::pow(w * sc, 0.4)};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(S[i], 0.02 * expected_ge[i] + 0.06 * visc[i], 1e-14) << i;
  }
}

// Without the protocol (omega = 0: follow the samples' strain only), dense samples that hit
// the turning points (N even, t = k pi / w are samples) give the same gamma_E as with it.
TEST(Models, SampleIncrementsMatchExactWhenTurningPointsAreSampled) {
  Series exact = sample_protocol(Protocol::oscillatory(1.0, 0.1), 2 * pi / 0.1 / 400, 1201);
  Series plain = exact;
  plain.protocol = Protocol{};
  const std::vector<double> a = elastic_strain(exact, 0.06), b = elastic_strain(plain, 0.06);
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-12) << i;
}

TEST(Models, KelvinVoigtAndSimulate) {
  const Model m = make_model("kelvin-voigt");
  const Series s = simulate(m, Protocol::oscillatory(0.5, 0.2), 0.7, 50);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_DOUBLE_EQ(s.S[i], 0.02 * s.gamma[i] + 0.06 * s.gamma_dot[i]);  // paper eq. (8)
  }
}

TEST(Models, RegistryAndNamedParameters) {
  std::vector<std::string_view> names;
  for (const ModelEntry& e : model_registry()) names.push_back(e.name);
  EXPECT_EQ(names, (std::vector<std::string_view>{"kelvin-voigt", "bingham", "otsuki-hayakawa"}));

  Model m = make_model("otsuki-hayakawa");
  EXPECT_EQ(m.name(), "otsuki-hayakawa");
  EXPECT_EQ(m.parameter_names(), (std::vector<std::string_view>{"G", "eta_prime", "gamma_c", "p"}));
  m.set("G", 0.03);  // what --set model.G=0.03 does
  EXPECT_DOUBLE_EQ(m.get("G"), 0.03);
  EXPECT_DOUBLE_EQ(std::get<OtsukiHayakawa>(m.variant()).G, 0.03);
  const std::vector<ParameterInfo> info = m.parameters();
  EXPECT_DOUBLE_EQ(info[0].value, 0.03);
  EXPECT_DOUBLE_EQ(info[0].default_value, 0.02);
  EXPECT_DOUBLE_EQ(info[3].default_value, 0.4);
  EXPECT_THROW(m.set("gamma_c", -1.0), std::invalid_argument);
  EXPECT_DOUBLE_EQ(m.get("gamma_c"), 0.06);  // unchanged after the rejected set
  EXPECT_THROW(m.get("nope"), std::invalid_argument);
  EXPECT_THROW(make_model("maxwell"), std::invalid_argument);
  EXPECT_EQ(make_model("bingham").parameter_names(),
            (std::vector<std::string_view>{"G", "eta", "gamma_c"}));
}

}  // namespace
}  // namespace granrheo::analysis
