#include "quadtrack/plant/vehicle_plant.hpp"

#include "quadtrack/plant/attitude_plant.hpp"
#include "quadtrack/plant/plant.hpp"

namespace quadtrack::plant {

std::unique_ptr<VehiclePlant> make_plant(const PlantSettings& settings, const State& initial) {
  if (settings.type == PlantType::kAttitude)
    return std::make_unique<AttitudePlant>(settings, initial);
  return std::make_unique<Plant>(settings, initial);
}

}  // namespace quadtrack::plant
