#include "analysis/models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granrheo::analysis {

std::vector<double> elastic_strain(const Series& s, double gamma_c) {
  s.check();
  if (!(gamma_c > 0.0)) throw std::invalid_argument("elastic_strain: gamma_c must be > 0");
  const Protocol& protocol = s.protocol;
  double ge = 0.0, g_prev = 0.0, t_prev = 0.0;  // gamma_E = 0 at gamma = 0, t = 0
  const auto step = [&](double g) {
    ge = std::clamp(ge + (g - g_prev), -gamma_c, gamma_c);  // clipped increment, see header
    g_prev = g;
  };
  std::vector<double> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    // The protocol's turning points strictly inside (t_prev, t_i): between two of them the
    // strain is monotone, where clipping per increment is exact.
    for (const double t : protocol.breakpoints(t_prev, s.t[i])) {
      if (t < s.t[i]) step(protocol.strain(t));
    }
    t_prev = s.t[i];
    step(s.gamma[i]);
    out[i] = ge;
  }
  return out;
}

double signed_power(double x, double p) {
  return x > 0.0 ? std::pow(x, p) : (x < 0.0 ? -std::pow(-x, p) : 0.0);
}

namespace {

void require(bool ok, std::string_view what) {
  if (!ok) throw std::invalid_argument(std::string(what));
}

}  // namespace

void KelvinVoigt::validate() const {
  require(std::isfinite(G) && std::isfinite(eta), "kelvin-voigt: parameters must be finite");
}

std::vector<double> KelvinVoigt::stress(const Series& s) const {
  s.check();
  std::vector<double> S(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    S[i] = G * s.gamma[i] + eta * s.gamma_dot[i];  // paper eq. (8)
  }
  return S;
}

void ElasticBingham::validate() const {
  require(std::isfinite(G) && std::isfinite(eta), "bingham: parameters must be finite");
  require(std::isfinite(gamma_c) && gamma_c > 0.0, "bingham: gamma_c must be > 0");
}

std::vector<double> ElasticBingham::stress(const Series& s) const {
  std::vector<double> S = elastic_strain(s, gamma_c);
  for (std::size_t i = 0; i < s.size(); ++i) {
    // paper eq. (9): G gamma_E elastic; G gamma_c sgn(gamma_E) + eta gamma_dot once yielded
    const bool yielded = bingham_yielded(S[i], s.gamma_dot[i], gamma_c);
    S[i] = G * S[i] + (yielded ? eta * s.gamma_dot[i] : 0.0);
  }
  return S;
}

void OtsukiHayakawa::validate() const {
  require(std::isfinite(G) && std::isfinite(eta_prime),
          "otsuki-hayakawa: parameters must be finite");
  require(std::isfinite(gamma_c) && gamma_c > 0.0, "otsuki-hayakawa: gamma_c must be > 0");
  require(std::isfinite(p) && p > 0.0, "otsuki-hayakawa: p must be > 0");
}

std::vector<double> OtsukiHayakawa::stress(const Series& s) const {
  std::vector<double> S = elastic_strain(s, gamma_c);
  for (std::size_t i = 0; i < s.size(); ++i) {
    S[i] = G * S[i] + eta_prime * signed_power(s.gamma_dot[i], p);  // paper eq. (16)
  }
  return S;
}

std::string_view Model::name() const {
  return std::visit([](const auto& m) { return m.name; }, v_);
}

std::vector<ParameterInfo> Model::parameters() const {
  return std::visit(
      [](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        const M defaults{};
        std::vector<ParameterInfo> out;
        for (const auto& slot : M::parameters()) {
          out.push_back({slot.name, m.*slot.member, defaults.*slot.member, slot.description});
        }
        return out;
      },
      v_);
}

std::vector<std::string_view> Model::parameter_names() const {
  std::vector<std::string_view> names;
  for (const ParameterInfo& p : parameters()) names.push_back(p.name);
  return names;
}

namespace {

// The member of `m` called `parameter`, or throw.
template <class M>
auto& member(M& m, std::string_view parameter) {
  for (const auto& slot : std::decay_t<M>::parameters()) {
    if (slot.name == parameter) return m.*slot.member;
  }
  throw std::invalid_argument(std::string(m.name) + ": no parameter '" + std::string(parameter) +
                              "'");
}

}  // namespace

double Model::get(std::string_view parameter) const {
  return std::visit([&](const auto& m) { return member(m, parameter); }, v_);
}

void Model::set(std::string_view parameter, double value) {
  std::visit(
      [&](auto& m) {
        auto trial = m;
        member(trial, parameter) = value;
        trial.validate();  // throws before `m` is touched
        m = trial;
      },
      v_);
}

std::vector<double> Model::stress(const Series& s) const {
  return std::visit([&](const auto& m) { return m.stress(s); }, v_);
}

std::span<const ModelEntry> model_registry() {
  static constexpr std::array<ModelEntry, 3> registry{{
      {KelvinVoigt::name, [] { return Model(KelvinVoigt{}); }},
      {ElasticBingham::name, [] { return Model(ElasticBingham{}); }},
      {OtsukiHayakawa::name, [] { return Model(OtsukiHayakawa{}); }},
  }};
  return registry;
}

Model make_model(std::string_view name) {
  std::string known;
  for (const ModelEntry& e : model_registry()) {
    if (e.name == name) return e.make();
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  }
  throw std::invalid_argument("unknown model '" + std::string(name) + "' (known: " + known + ")");
}

Series simulate(const Model& model, const Protocol& protocol, double dt, std::size_t count) {
  Series s = sample_protocol(protocol, dt, count);
  s.S = model.stress(s);
  return s;
}

}  // namespace granrheo::analysis
