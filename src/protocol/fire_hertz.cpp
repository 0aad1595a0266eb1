// The Hertzian law's FIRE, alone in its unit (protocol/fire_laws.hpp says why).
#include "protocol/fire_laws.hpp"

namespace granrheo::protocol {

GRANRHEO_FIRE_FOR_LAW(, 2, contact::HertzDashpotContact);
GRANRHEO_FIRE_FOR_LAW(, 3, contact::HertzDashpotContact);

}  // namespace granrheo::protocol
