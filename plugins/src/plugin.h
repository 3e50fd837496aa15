// Registration of a plugin class with MuJoCo: the lambdas every plugin's RegisterPlugin()
// would otherwise repeat. The object lives in d->plugin_data[instance].
//
// T provides: static std::unique_ptr<T> Create(const mjModel*, int instance) (null after a
// mju_warning on bad attributes, so the model does not compile) and
// void Compute(const mjModel*, mjData*, int instance, int capability_bit). Optional:
// void Reset(mjtNum* state) const and void Advance(const mjModel*, mjData*, int instance),
// wired by RegisterStateful for plugins that keep dynamic state in d->plugin_state.
#ifndef MONORAIL_PLUGINS_PLUGIN_H_
#define MONORAIL_PLUGINS_PLUGIN_H_

#include <cstddef>
#include <cstdint>
#include <memory>

#include <mujoco/mjplugin.h>
#include <mujoco/mujoco.h>

namespace monorail {

// The descriptor of plugin T (named T::kName) with the capabilities, the stage its sensor
// needs and its attributes, listed once.
template <class T, size_t N>
mjpPlugin Descriptor(int capabilities, mjtStage stage, const char* const (&attributes)[N]) {
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = T::kName;
  plugin.capabilityflags |= capabilities;
  plugin.needstage = stage;
  plugin.nattribute = static_cast<int>(N);
  plugin.attributes = attributes;
  return plugin;
}

// The descriptor of a passive-force + sensor plugin T, its attributes listed once; nstate
// and nsensordata are T's constants kStates and kSensorDim (a plugin whose sizes depend on
// its configuration sets its own afterwards).
//
// The outputs are computed with the passive forces (mj_passive, velocity stage) and written
// to d->sensordata there (PublishSensor), so a reader between mj_step1 and mj_step2 sees
// this step's values. The sensor stage is the acceleration stage, where the sensor call
// writes the same values again (the contact plugin writes its 501 values straight into
// sensordata in the passive call and leaves them): a velocity-stage plugin sensor would
// make MuJoCo compute mj_subtreeVel every step (0.5 us of a 13 us step), which none of
// ours reads.
template <class T, size_t N>
mjpPlugin PassiveSensor(const char* const (&attributes)[N]) {
  return Descriptor<T>(mjPLUGIN_PASSIVE | mjPLUGIN_SENSOR, mjSTAGE_ACC, attributes);
}

// nstate and nsensordata of a plugin T of fixed sizes, T::kStates and T::kSensorDim.
template <class T>
void FixedSizes(mjpPlugin* plugin) {
  plugin->nstate = +[](const mjModel*, int) { return T::kStates; };
  plugin->nsensordata = +[](const mjModel*, int, int) { return T::kSensorDim; };
}

// Write the n states a compute prepared into the instance's plugin_state (in `advance`,
// so that the step's compute sees the states of its start).
inline void StoreState(const mjModel* m, mjData* d, int instance, const mjtNum* next, int n) {
  mju_copy(d->plugin_state + m->plugin_stateadr[instance], next, n);
}

// True when MuJoCo skips the passive forces, and with them the plugins' passive compute
// (mj_passive with both spring and damper forces disabled): a sensor then computes its
// outputs itself.
inline bool PassiveSkipped(const mjModel* m) {
  return (m->opt.disableflags & mjDSBL_SPRING) && (m->opt.disableflags & mjDSBL_DAMPER);
}

// Copy a plugin's n outputs into the sensordata of its sensor (none: sensor < 0).
inline void PublishSensor(const mjModel* m, mjData* d, int sensor, const mjtNum* out, int n) {
  if (sensor >= 0) mju_copy(d->sensordata + m->sensor_adr[sensor], out, n);
}

template <class T>
T* Instance(const mjData* d, int instance) {
  return reinterpret_cast<T*>(d->plugin_data[instance]);
}

// Fill init and destroy of `plugin` for objects of type T: init builds one with
// T::Create (null: the model does not compile), destroy deletes it.
template <class T>
void SetObjectLifetime(mjpPlugin* plugin) {
  plugin->init = +[](const mjModel* m, mjData* d, int instance) {
    std::unique_ptr<T> p = T::Create(m, instance);
    if (!p) return -1;
    d->plugin_data[instance] = reinterpret_cast<uintptr_t>(p.release());
    return 0;
  };
  plugin->destroy = +[](mjData* d, int instance) {
    delete Instance<T>(d, instance);
    d->plugin_data[instance] = 0;
  };
}

// Fill init, destroy and compute of `plugin` for T and register it.
template <class T>
void Register(mjpPlugin* plugin) {
  SetObjectLifetime<T>(plugin);
  if (!plugin->reset) plugin->reset = +[](const mjModel*, mjtNum*, void*, int) {};
  plugin->compute = +[](const mjModel* m, mjData* d, int instance, int capability_bit) {
    Instance<T>(d, instance)->Compute(m, d, instance, capability_bit);
  };
  mjp_registerPlugin(plugin);
}

// As Register, with T's Reset of its plugin_state and its Advance after each step.
template <class T>
void RegisterStateful(mjpPlugin* plugin) {
  plugin->reset = +[](const mjModel*, mjtNum* state, void* data, int) {
    reinterpret_cast<T*>(data)->Reset(state);
  };
  plugin->advance = +[](const mjModel* m, mjData* d, int instance) {
    Instance<T>(d, instance)->Advance(m, d, instance);
  };
  Register<T>(plugin);
}

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_PLUGIN_H_
