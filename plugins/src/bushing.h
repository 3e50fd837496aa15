// monorail.bushing: a linear bushing between two sites, in the axes of the bottom body.
//
// Per axis of the bottom body (the bogie): stiffness, damping and a preload, about the
// rest vector top-minus-bottom; both bodies take the force at the element's midpoint, equal
// and opposite, so a bushing adds no couple of its own. The secondary suspension is eight of
// them: the air springs (K6, K6, K1 with the body's weight as preload), the lateral air
// suspension (K5) and the traction links (thesis eq. 2.29, 2.33, 2.34).
//
// Attributes (all required):
//   top_site, bottom_site    site names (car-body end, bogie end)
//   stiffness_N_per_m        "kx ky kz" >= 0, bottom-body axes
//   damping_Ns_per_m         "cx cy cz" >= 0
//   rest_m                   "x y z": top minus bottom at zero force but the preload
//   preload_N                "fx fy fz": force on the top end at rest
// Sensor (9): deflection [m], its rate [m/s], force on the top end [N], bottom-body axes.
#ifndef MONORAIL_PLUGINS_BUSHING_H_
#define MONORAIL_PLUGINS_BUSHING_H_

#include <memory>

#include <mujoco/mujoco.h>

namespace monorail {

class Bushing {
 public:
  static constexpr char kName[] = "monorail.bushing";
  static constexpr int kSensorDim = 9;
  static constexpr int kStates = 0;

  static std::unique_ptr<Bushing> Create(const mjModel* m, int instance);
  static void RegisterPlugin();

  // deflection, rate and force (3 each, bottom-body axes) and the world force and midpoint.
  void Evaluate(const mjModel* m, const mjData* d, mjtNum out[9], mjtNum force_world[3],
                mjtNum midpoint[3]) const;
  // Passive: the forces, and the outputs kept for the sensor (PassiveSensor in plugin.h).
  void Compute(const mjModel* m, mjData* d, int instance, int capability_bit);

 private:
  Bushing() = default;
  int top_site_ = -1, bottom_site_ = -1, top_body_ = -1, bottom_body_ = -1, sensor_ = -1;
  mjtNum stiffness_[3] = {0}, damping_[3] = {0}, rest_[3] = {0}, preload_[3] = {0};
  mjtNum out_[kSensorDim] = {0};  // the outputs of the last passive compute
};

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_BUSHING_H_
