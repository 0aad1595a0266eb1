// A normal contact law composed of an elastic and a damping part (LAMMPS GRANULAR's composed
// sub-models).
//
// Any pair of value types with `force(const ContactRecord&)` composes; the force loop
// (integrate/contact_forces.hpp) is written once for every composition. The parts are kept apart
// in the result because the paper's stress splits into elastic and dissipative contributions
// (paper eq. 7). A damping part goes with the spring whose mode weight it shares (ModeScale):
// the linear dashpot with the linear spring, the Hertzian dashpot with the Hertzian spring.
#pragma once

#include "contact/contact_record.hpp"
#include "contact/hertz_dashpot.hpp"
#include "contact/hertz_spring.hpp"
#include "contact/linear_dashpot.hpp"
#include "contact/linear_spring.hpp"

namespace granrheo::contact {

template <class Elastic, class Damping>
struct NormalContact {
  Elastic elastic;
  Damping damping;

  NormalForce evaluate(const ContactRecord& c) const {
    return {elastic.force(c), damping.force(c)};
  }
  double energy(const ContactRecord& c) const { return elastic.energy(c); }
  // Stiffness and damping of a contact are mode_scale() times mode_weight(c) (ModeScale).
  ModeScale mode_scale() const { return {elastic.stiffness_scale(), damping.damping_scale()}; }
  static double mode_weight(const ContactRecord& c) { return Elastic::mode_weight(c); }
  // The law without its dashpot, for energy minimisation (FIRE) and other evaluations at rest.
  NormalContact without_damping() const { return {elastic, Damping{0.0}}; }
};

// The paper's law: linear spring plus linear dashpot (paper eqs. 1-2).
using SpringDashpot = NormalContact<LinearSpring, LinearDashpot>;
// Hertzian spring with its matching dashpot.
using HertzDashpotContact = NormalContact<HertzSpring, HertzDashpot>;

inline SpringDashpot spring_dashpot(double k, double eta) {
  return SpringDashpot{LinearSpring{k}, LinearDashpot{eta}};
}

inline HertzDashpotContact hertz(double k, double eta) {
  return HertzDashpotContact{HertzSpring{k}, HertzDashpot{eta}};
}

}  // namespace granrheo::contact
