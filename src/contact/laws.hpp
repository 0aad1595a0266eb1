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

#include "contact/normal_contact.hpp"

namespace granrheo::contact {

// "linear" is the paper's. Append, never insert: a prepared packing file holds its law as the
// position in this list (io/packing_file.cpp), so a position must keep its law.
inline constexpr const char* kContactLawNames[] = {"linear", "hertz"};

using AnyLaw = std::variant<SpringDashpot, HertzDashpotContact>;
static_assert(std::variant_size_v<AnyLaw> == std::size(kContactLawNames),
              "one name per law, in the order of AnyLaw's alternatives");

// The law of that name with normal spring constant k and dashpot eta; std::invalid_argument for
// a name not in kContactLawNames.
inline AnyLaw make_law(std::string_view name, double k, double eta) {
  if (name == "linear") return spring_dashpot(k, eta);
  if (name == "hertz") return hertz(k, eta);
  throw std::invalid_argument("unknown contact law \"" + std::string(name) + "\"");
}

inline std::string_view law_name(const AnyLaw& law) { return kContactLawNames[law.index()]; }

// body(law) with the law as its own type: the one dispatch of a run.
template <class Body>
decltype(auto) with_law(const AnyLaw& law, Body&& body) {
  return std::visit(std::forward<Body>(body), law);
}

}  // namespace granrheo::contact
