// Macroscopic observables from the parts of the sums of one output step (StepObservables).
//
// Shear stress (paper eq. 7, with the standard Irving-Kirkwood kinetic term):
//   S = -(1/V) [ sum_{i<j} r_ij,x f_ij,y + sum_i p_i,x p_i,y / m ]
// split into S_el (elastic contact forces), S_dis (dissipative contact forces) and S_kin. The
// paper prints the kinetic term with 1/(2m); the factor 1/m is the one that follows from the
// momentum flux, and the term is orders of magnitude below the contact part here.
// Pressure:  P = (1/(d V)) [ sum_{i<j} r_ij . f_ij + sum_i m |v_i|^2 ].
// Dissipation rate: D = sum_{i<j} eta v_ij^2, with the boundary's power V S gamma_dot it closes
// the energy balance d(E_el + E_kin)/dt = V S gamma_dot - D
// (tests/physics/energy_balance_test.cpp). The sign convention makes S > 0 for gamma > 0 in the
// elastic regime and P > 0 for repulsion. The parts are added in their fixed order (tasks of the
// list, blocks of grains), so the result is the same for any thread count.
#pragma once

#include <algorithm>
#include <cstdint>

#include "integrate/contact_forces.hpp"

namespace granrheo {

struct StressSample {
  double shear_stress = 0.0;              // S
  double shear_stress_elastic = 0.0;      // S_el
  double shear_stress_dissipative = 0.0;  // S_dis
  double shear_stress_kinetic = 0.0;      // S_kin
  double pressure = 0.0;                  // P
  double elastic_energy = 0.0;            // sum of contact energies
  double kinetic_energy = 0.0;            // sum of m |v|^2 / 2 (peculiar) + I |w|^2 / 2
  double dissipation_rate = 0.0;          // D: power taken out by the dashpots, sum eta v_ij^2
  double contact_number = 0.0;            // Z: mean number of contacts per grain
  double max_overlap_ratio = 0.0;         // largest overlap / smaller diameter of its pair
  double sliding_fraction = 0.0;          // of the contacts, those at the Coulomb limit
};

// `grains`: the number of grains (for the mean contact number).
template <int D>
StressSample reduce_stress(const StepObservables& parts, std::size_t grains, double volume) {
  StressSample sample;
  ContactSums contact;
  for (const ContactSums& part : parts.contact_parts) contact.add(part);
  KineticSums kinetic;
  for (const KineticSums& part : parts.kinetic_parts) kinetic.add(part);
  // paper eq. (7)
  sample.shear_stress_elastic = -contact.elastic_xy / volume;
  sample.shear_stress_dissipative = -contact.dissipative_xy / volume;
  sample.shear_stress_kinetic = -kinetic.xy / volume;
  sample.shear_stress =
      sample.shear_stress_elastic + sample.shear_stress_dissipative + sample.shear_stress_kinetic;
  sample.pressure = (contact.virial_trace + kinetic.trace) / (D * volume);
  sample.elastic_energy = contact.elastic_energy;
  // Rotation only with friction; without, the sum is zero and E_kin keeps its bits.
  sample.kinetic_energy = 0.5 * kinetic.trace + 0.5 * kinetic.rotational;
  sample.dissipation_rate = contact.dissipation;
  sample.max_overlap_ratio = contact.max_overlap_ratio;
  sample.sliding_fraction = contact.contacts == 0 ? 0.0
                                                  : static_cast<double>(contact.sliding) /
                                                        static_cast<double>(contact.contacts);
  // Each contact counts for both of its grains.
  sample.contact_number =
      grains == 0 ? 0.0 : 2.0 * static_cast<double>(contact.contacts) / static_cast<double>(grains);
  return sample;
}

}  // namespace granrheo
