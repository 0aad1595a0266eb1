// One simulated sample: grains, boundary, neighbor list and integrator, assembled once.
//
// The integrator is that of the run's contact law (contact/laws.hpp), held as one alternative of
// a variant: a step loop dispatches on it once (with_integrator) and then calls the law's
// integrator directly, so the steps make no dispatch of their own; step() and step_observed()
// dispatch per call, for callers outside a step loop (tests, tools).
#pragma once

#include <utility>
#include <variant>

#include "contact/laws.hpp"
#include "core/particles.hpp"
#include "integrate/sllod_leapfrog.hpp"
#include "neighbor/verlet_list.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo::protocol {

// SllodLeapfrog<D, Law> for every law of AnyLaw.
template <int D, class Laws>
struct IntegratorsOf;
template <int D, class... Laws>
struct IntegratorsOf<D, std::variant<Laws...>> {
  using type = std::variant<SllodLeapfrog<D, Laws>...>;
};

template <int D>
struct Simulation {
  using AnyIntegrator = typename IntegratorsOf<D, contact::AnyLaw>::type;

  Simulation(Particles<D> grains, LeesEdwards<D> lees_edwards, const contact::AnyLaw& law,
             double dt, double skin, int velocity_corrections = 1)
      : particles(std::move(grains)),
        boundary(std::move(lees_edwards)),
        list(2.0 * particles.max_radius(), skin),
        integrator(contact::with_law(law,
                                     [&](const auto& chosen) -> AnyIntegrator {
                                       return SllodLeapfrog<D, std::decay_t<decltype(chosen)>>(
                                           dt, chosen, velocity_corrections);
                                     })),
        law_(law) {
    // A frictional law's grains rotate (Particles, spins at rest unless they have spins).
    const bool frictional = contact::with_law(law, [](const auto& chosen) {
      return contact::is_frictional_v<std::decay_t<decltype(chosen)>>;
    });
    if (frictional && !particles.rotates()) particles.enable_rotation();
    boundary.set_time(0.0);
    list.build(particles, boundary);
  }

  // body(integrator) with the law's integrator as its own type.
  template <class Body>
  decltype(auto) with_integrator(Body&& body) {
    return std::visit(std::forward<Body>(body), integrator);
  }

  // Advances one step; step_observed also returns the observables at t_n.
  void step(Step n) {
    with_integrator([&](auto& chosen) { chosen.step(particles, boundary, list, n); });
  }
  StressSample step_observed(Step n) {
    with_integrator([&](auto& chosen) { chosen.step(particles, boundary, list, n, &observables); });
    return observed();
  }
  // The observables of the last observed step.
  StressSample observed() const {
    return reduce_stress<D>(observables, particles.size(), boundary.box().volume());
  }

  // The contacts of the last step, at its positions r_n.
  const ContactSet<D>& contacts() const {
    return std::visit([](const auto& chosen) -> const ContactSet<D>& { return chosen.contacts(); },
                      integrator);
  }
  const contact::AnyLaw& law() const { return law_; }
  double dt() const {
    return std::visit([](const auto& chosen) { return chosen.dt(); }, integrator);
  }

  Particles<D> particles;
  LeesEdwards<D> boundary;
  VerletList<D> list;
  AnyIntegrator integrator;
  StepObservables observables;

 private:
  contact::AnyLaw law_;
};

}  // namespace granrheo::protocol
