// monorail.guideway_contact: the vehicle's tires against the analytic guideway.
//
// For every tire: project the wheel centre onto the track, find its surface (running
// surface on top, or the beam side at the guide or stabilizing height, with cant, warp and
// that surface's roughness), the radial deflection and its rate (the approach to the fixed,
// canted, warped and rough surface, including the tire's tilt), the contact point and frame
// and the slip velocities; relax the slips (first order, exact update, finite at
// standstill; states in plugin_state); call the group's tire model; apply the force
// Fn n + Fx x + Fy y at the contact point and the aligning moment Mz n to the wheel body.
// The same arithmetic as monorail_sim/contact.py and the tire models of monorail_sim/tires/.
//
// Contact frame: n the surface's outward normal (from the beam into the tire), x the
// rolling direction (along the travel direction), y = n x x.
//
// Attributes: the guideway, either guideway_file or straight_beam_m ("x0 length" [m]: a
// straight level smooth test beam along world x); wheels (body names); spin_axis (3 per tire,
// wheel-body frame); group (0 running, 1 guide, 2 stabilizing); side (+1 left, -1 right);
// surface (roughness row); radius_m (unloaded radius plus the preload interference);
// offset_m (face distance from the centreline); max_deflection_m (the deflection past
// which the tire is flat to its hub: the run has diverged); <group>_model, <group>_params,
// <group>_relaxation_m ("lateral longitudinal") for group in running, guide, stabilizing;
// tangential (1: slip forces on, 0: normal forces only).
// Sensor: kBlocks blocks of n values (quantity-major, see kBlockNames), then a status:
// -1 all well; i < n: tire i is the first whose projection failed; n + i: tire i is the
// first compressed beyond its max_deflection_m.
#ifndef MONORAIL_PLUGINS_GUIDEWAY_CONTACT_H_
#define MONORAIL_PLUGINS_GUIDEWAY_CONTACT_H_

#include <memory>
#include <vector>

#include <mujoco/mujoco.h>

#include "guideway.h"
#include "tires/tire_model.h"

namespace monorail {

class GuidewayContact {
 public:
  static constexpr char kName[] = "monorail.guideway_contact";
  // normal_force, longitudinal_force, lateral_force, aligning_moment, deflection,
  // slip_angle, slip_ratio, contact, station, deflection_rate, v_lat, v_long, v_roll,
  // then the contact frame: point, normal, rolling and lateral direction (3 each).
  // Python reads them by name from monorail_sim/contact.py SENSOR_BLOCKS (the one table;
  // the co-simulation checks the sensor's size against it at set-up).
  static constexpr int kBlocks = 25;
  static constexpr int kStatesPerTire = 4;  // u_lat, u_long, station, node (Newton start)

  static std::unique_ptr<GuidewayContact> Create(const mjModel* m, int instance);
  static void RegisterPlugin();

  int n() const { return static_cast<int>(body_.size()); }
  void Reset(mjtNum* state) const;
  void Compute(const mjModel* m, mjData* d, int instance, int capability_bit);
  void Advance(const mjModel* m, mjData* d, int instance) const;

 private:
  GuidewayContact() = default;
  std::shared_ptr<const Guideway> guideway_;
  std::vector<int> body_, group_, surface_;
  std::vector<double> axis_, side_, radius_, offset_, max_deflection_;
  const TireModel* model_[3] = {nullptr, nullptr, nullptr};
  std::vector<double> params_[3];
  double sigma_[3][2] = {{1, 1}, {1, 1}, {1, 1}};
  bool tangential_ = true;
  int sensor_ = -1;
  // outputs of the last compute and the states it advanced to
  std::vector<double> out_, next_;
  int status_ = -1;
};

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_GUIDEWAY_CONTACT_H_
