// The linear law's FIRE, alone in its unit (protocol/fire_laws.hpp says why).
#include "protocol/fire_laws.hpp"

namespace granrheo::protocol {

GRANRHEO_FIRE_FOR_LAW(, 2, contact::SpringDashpot);
GRANRHEO_FIRE_FOR_LAW(, 3, contact::SpringDashpot);

}  // namespace granrheo::protocol
