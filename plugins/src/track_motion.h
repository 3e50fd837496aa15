// monorail.track_motion: bodies and accelerometers relative to the track, as a sensor.
//
// For every body: its frame origin projected onto the guideway (station s, offsets y and
// z in the canted track frame at s) and its orientation relative to that frame, the
// rotation T^T R (T the track axes t, ey, ez as columns, R the body's) split z-y-x into
// roll, pitch and yaw. For every accelerometer: its reading (specific force, site frame)
// in the track axes at the first body's station. The same arithmetic as
// monorail_sim/full/channels.py body_motion, which the tests hold it to.
//
// Attributes: guideway_file or straight_beam_m ("x0 length" [m], as monorail.
// guideway_contact); bodies (body names, the first one the frame of the accelerometers);
// accelerometers (names of accelerometer sensors, may be empty: "-").
// State (2 per body): station and node of the last projection (Newton's start).
// Sensor: per body station [m, the guideway's], lateral, vertical [m], roll, pitch, yaw
// [rad] (6 values, body after body); per accelerometer x, y, z in the track axes
// [m/s^2]; then a status: -1 every body projected, else the index of the first that
// was not (off the route), whose values are then 0.
//
// Computed in the acceleration stage, after MuJoCo's own sensors of that stage (the
// accelerometers), from the step's start state like every sensor of the step.
#ifndef MONORAIL_PLUGINS_TRACK_MOTION_H_
#define MONORAIL_PLUGINS_TRACK_MOTION_H_

#include <memory>
#include <vector>

#include <mujoco/mujoco.h>

#include "guideway.h"

namespace monorail {

class TrackMotion {
 public:
  static constexpr char kName[] = "monorail.track_motion";
  static constexpr int kPerBody = 6;     // station, lateral, vertical, roll, pitch, yaw
  static constexpr int kPerAccel = 3;    // x, y, z in the track axes
  static constexpr int kStatesPerBody = 2;  // station, node

  static std::unique_ptr<TrackMotion> Create(const mjModel* m, int instance);
  static void RegisterPlugin();

  void Reset(mjtNum* state) const;
  void Compute(const mjModel* m, mjData* d, int instance, int capability_bit);
  void Advance(const mjModel* m, mjData* d, int instance) const;

 private:
  TrackMotion() = default;
  std::shared_ptr<const Guideway> guideway_;
  std::vector<int> body_, accel_;
  int sensor_ = -1;
  std::vector<double> out_, next_;
};

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_TRACK_MOTION_H_
