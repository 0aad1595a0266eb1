// The contact laws a run can select (`[contact] law`), and the one place that turns the name
// into a law: everything else is written once for any law, as a template on its type, and a
// run is dispatched on the law once, before its step loop (AnyLaw, with_law).
//
// Adding a law: its header in src/contact/ (docs/ARCHITECTURE.md, "Adding a contact law"), its
// name in kContactLawNames and its alternative in AnyLaw and make_law.
#pragma once

#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "contact/frictional_contact.hpp"
#include "contact/normal_contact.hpp"

namespace granrheo::contact {

// "linear" is the paper's. Append, never insert: a prepared packing file holds its law as the
// position in this list (io/packing_file.cpp), so a position must keep its law.
inline constexpr const char* kContactLawNames[] = {"linear", "hertz", "linear-friction",
                                                   "hertz-mindlin"};

using AnyLaw = std::variant<SpringDashpot, HertzDashpotContact, LinearFriction, HertzMindlin>;
static_assert(std::variant_size_v<AnyLaw> == std::size(kContactLawNames),
              "one name per law, in the order of AnyLaw's alternatives");

// The constants of every law (config keys contact.k, contact.eta, contact.kt, contact.eta_t,
// contact.mu); a frictionless law reads only k and eta.
struct LawParameters {
  double k = 1.0;
  double eta = 1.0;
  double kt = 2.0 / 7.0;
  double eta_t = 0.5;
  double mu = 0.5;
};

// Whether the law of that name has a tangential part (reads kt, eta_t and mu).
inline bool law_has_friction(std::string_view name) {
  return name == "linear-friction" || name == "hertz-mindlin";
}

// The law of that name with those constants; std::invalid_argument for a name not in
// kContactLawNames.
inline AnyLaw make_law(std::string_view name, const LawParameters& p) {
  const CoulombSpringDashpot tangential{p.kt, p.eta_t, p.mu};
  if (name == "linear") return spring_dashpot(p.k, p.eta);
  if (name == "hertz") return hertz(p.k, p.eta);
  if (name == "linear-friction") return LinearFriction{spring_dashpot(p.k, p.eta), tangential};
  if (name == "hertz-mindlin") return HertzMindlin{hertz(p.k, p.eta), tangential};
  throw std::invalid_argument("unknown contact law \"" + std::string(name) + "\"");
}

// The normal part of a law: the law itself when it has no tangential part. FIRE minimises the
// normal springs' energy (a packing at rest has no tangential stretch).
template <class Law>
const auto& normal_part(const Law& law) {
  if constexpr (is_frictional_v<Law>) {
    return law.normal;
  } else {
    return law;
  }
}

inline std::string_view law_name(const AnyLaw& law) { return kContactLawNames[law.index()]; }

// body(law) with the law as its own type: the one dispatch of a run.
template <class Body>
decltype(auto) with_law(const AnyLaw& law, Body&& body) {
  return std::visit(std::forward<Body>(body), law);
}

}  // namespace granrheo::contact
