// A normal law composed with a tangential law that keeps a contact history (tangential.hpp).
//
// The pair loop (integrate/contact_forces.hpp) asks a law whether it is frictional
// (is_frictional): a frictionless law's loop neither computes tangential velocities nor keeps
// a history, so the paper's law runs the code it ran before there was friction. A frictional
// law's tangential force scales with the normal law's mode weight w (1 for the linear law,
// sqrt(R* delta) for the Hertzian one: Hertz-Mindlin in LAMMPS's hertz/history form).
#pragma once

#include <type_traits>

#include "contact/normal_contact.hpp"
#include "contact/tangential.hpp"

namespace granrheo::contact {

template <class Normal, class Tangential>
struct FrictionalContact {
  Normal normal;
  Tangential tangential;

  NormalForce evaluate(const ContactRecord& c) const { return normal.evaluate(c); }
  template <int D>
  TangentialForce<D> evaluate_tangential(const ContactRecord& c,
                                         const TangentialRecord<D>& t) const {
    return tangential.evaluate(t, Normal::mode_weight(c));
  }
  double energy(const ContactRecord& c) const { return normal.energy(c); }
  template <int D>
  double tangential_energy(const ContactRecord& c, const std::array<double, D>& stretch) const {
    return tangential.template energy<D>(stretch, Normal::mode_weight(c));
  }
  ModeScale mode_scale() const { return normal.mode_scale(); }
  ModeScale tangential_mode_scale() const {
    return {tangential.stiffness_scale(), tangential.damping_scale()};
  }
  static double mode_weight(const ContactRecord& c) { return Normal::mode_weight(c); }
  FrictionalContact without_damping() const {
    Tangential undamped = tangential;
    undamped.eta_t = 0.0;
    return {normal.without_damping(), undamped};
  }
};

template <class Law>
struct is_frictional : std::false_type {};
template <class Normal, class Tangential>
struct is_frictional<FrictionalContact<Normal, Tangential>> : std::true_type {};
template <class Law>
inline constexpr bool is_frictional_v = is_frictional<Law>::value;

// The spring-dashpot with Cundall-Strack friction ("linear-friction").
using LinearFriction = FrictionalContact<SpringDashpot, CoulombSpringDashpot>;
// Hertz with Mindlin's tangential stiffness in LAMMPS's hertz/history form ("hertz-mindlin").
using HertzMindlin = FrictionalContact<HertzDashpotContact, CoulombSpringDashpot>;

}  // namespace granrheo::contact
