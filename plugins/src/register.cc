// Registers every monorail-sim engine plugin with MuJoCo when the library is loaded
// (mujoco.mj_loadPluginLibrary, or ctypes at `import mujoco` through the entry point).
//
// A plugin's struct layout is that of the headers it was built with: if the MuJoCo that
// loads the library is another version, nothing is registered, and the Python side reports
// the mismatch (monorail_plugins.build_version() against mujoco.mj_version()).
#include <mujoco/mjplugin.h>
#include <mujoco/mujoco.h>

#include "bushing.h"
#include "crosswind.h"
#include "drive.h"
#include "guideway_contact.h"
#include "mr_damper.h"
#include "track_motion.h"

extern "C" __attribute__((visibility("default"))) int monorail_plugins_mujoco_version() {
  return mjVERSION_HEADER;
}

extern "C" __attribute__((visibility("default"))) int monorail_plugins_registered() {
  return mj_version() == mjVERSION_HEADER;
}

mjPLUGIN_LIB_INIT(monorail_plugins) {
  if (mj_version() != mjVERSION_HEADER) return;
  monorail::Bushing::RegisterPlugin();
  monorail::GuidewayContact::RegisterPlugin();
  monorail::Crosswind::RegisterPlugin();
  monorail::Drive::RegisterPlugin();
  monorail::MRDamper::RegisterPlugin();
  monorail::TrackMotion::RegisterPlugin();
}
