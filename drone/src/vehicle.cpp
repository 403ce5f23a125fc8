#include "semvtr/drone/vehicle.hpp"

namespace semvtr {

std::string_view to_string(FlyingState state) {
  switch (state) {
    case FlyingState::landed: return "landed";
    case FlyingState::takingoff: return "takingoff";
    case FlyingState::hovering: return "hovering";
    case FlyingState::flying: return "flying";
    case FlyingState::landing: return "landing";
    case FlyingState::emergency: return "emergency";
  }
  return "unknown";
}

}  // namespace semvtr
