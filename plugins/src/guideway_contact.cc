#include "guideway_contact.h"

#include <cmath>
#include <sstream>
#include <string>

#include "config.h"
#include "plugin.h"
#include "rigid.h"

namespace monorail {
namespace {

constexpr char kAttrWheels[] = "wheels";
constexpr char kAttrAxis[] = "spin_axis";
constexpr char kAttrGroup[] = "group";
constexpr char kAttrSide[] = "side";
constexpr char kAttrSurface[] = "surface";
constexpr char kAttrRadius[] = "radius_m";
constexpr char kAttrOffset[] = "offset_m";
constexpr char kAttrMaxDeflection[] = "max_deflection_m";
constexpr char kAttrTangential[] = "tangential";
constexpr const char* kGroups[3] = {"running", "guide", "stabilizing"};
constexpr const char* kAttributes[] = {
    Guideway::kFileAttribute, Guideway::kStraightAttribute, kAttrWheels, kAttrAxis, kAttrGroup, kAttrSide, kAttrSurface, kAttrRadius,
    kAttrOffset, kAttrMaxDeflection, kAttrTangential,
    "running_model", "running_params", "running_relaxation_m",
    "guide_model", "guide_params", "guide_relaxation_m",
    "stabilizing_model", "stabilizing_params", "stabilizing_relaxation_m"};
enum Block { kFn = 0, kFx, kFy, kMz, kDelta, kAlpha, kKappa, kContact, kStation, kRate,
             kVLat, kVLong, kVRoll, kFrame };
constexpr double kBig = 1e12;

inline void Cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

}  // namespace

std::unique_ptr<GuidewayContact> GuidewayContact::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<GuidewayContact> g(new GuidewayContact());
  g->body_ = c.Ids(kAttrWheels, mjOBJ_BODY);
  int n = static_cast<int>(g->body_.size());
  g->axis_ = c.Numbers(kAttrAxis, 3 * n, -1.0, 1.0);
  for (double v : c.Numbers(kAttrGroup, n, 0, 2)) g->group_.push_back(static_cast<int>(v));
  g->side_ = c.Numbers(kAttrSide, n, -1.0, 1.0);
  for (double v : c.Numbers(kAttrSurface, n, 0, 5)) g->surface_.push_back(static_cast<int>(v));
  g->radius_ = c.Numbers(kAttrRadius, n, 1e-3, 10.0);
  g->offset_ = c.Numbers(kAttrOffset, n, -10.0, 10.0);
  g->max_deflection_ = c.Numbers(kAttrMaxDeflection, n, 1e-3, 10.0);
  g->tangential_ = c.Integer(kAttrTangential, 0, 1) == 1;
  for (int k = 0; k < 3; ++k) {
    std::string key = std::string(kGroups[k]) + "_model";
    std::string name = c.Text(key.c_str());
    g->model_[k] = FindTireModel(name);
    if (c.ok() && !g->model_[k]) {
      c.Fail(key, "unknown tire model '" + name + "'; known: " + TireModelNames());
    }
    key = std::string(kGroups[k]) + "_params";
    g->params_[k] = c.List(key.c_str(), kCommonParams, -kBig, kBig);
    if (c.ok() && static_cast<int>(g->params_[k].size()) != g->model_[k]->n_params) {
      c.Fail(key, "tire model '" + name + "' takes " + std::to_string(g->model_[k]->n_params) +
                      " parameters, got " + std::to_string(g->params_[k].size()));
    }
    if (c.ok()) {
      const std::vector<double>& p = g->params_[k];
      for (int j : {kRadialStiffness, kCornering, kLongitudinal, kFriction}) {
        if (!(p[j] > 0.0)) c.Fail(key, "parameter " + std::to_string(j) + " must be > 0");
      }
      if (!(p[kRadialDamping] >= 0.0)) c.Fail(key, "radial damping must be >= 0");
      if (!(p[kAligning] >= 0.0)) c.Fail(key, "aligning stiffness must be >= 0");
    }
    key = std::string(kGroups[k]) + "_relaxation_m";
    std::vector<double> sigma = c.Numbers(key.c_str(), 2, 1e-6, 100.0);
    g->sigma_[k][0] = sigma[0];
    g->sigma_[k][1] = sigma[1];
  }
  for (int i = 0; c.ok() && i < n; ++i) {
    if (g->side_[i] != 1.0 && g->side_[i] != -1.0) c.Fail(kAttrSide, "expected +1 or -1");
  }
  // the guideway: a file, or a straight test beam
  g->guideway_ = Guideway::Configured(&c);
  if (!c.Report()) return nullptr;
  g->sensor_ = InstanceSensor(m, instance);
  g->out_.assign(static_cast<size_t>(kBlocks) * n + 1, 0.0);
  g->next_.assign(static_cast<size_t>(kStatesPerTire) * n, 0.0);
  return g;
}

void GuidewayContact::Reset(mjtNum* state) const {
  // Newton starts at station 0 (the run-in's start); slips at rest
  for (int i = 0; i < kStatesPerTire * n(); ++i) state[i] = 0.0;
}

void GuidewayContact::Compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  int n = this->n();
  // the outputs go straight into the sensor's sensordata (a copy of its 501 values was
  // 2 % of the step), or, for a model without the sensor, into out_
  double* out = sensor_ >= 0 ? d->sensordata + m->sensor_adr[sensor_] : out_.data();
  auto at = [&](int block, int i) -> double& { return out[block * n + i]; };
  if (capability_bit & mjPLUGIN_PASSIVE) {
    const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
    double dt = m->opt.timestep;
    status_ = -1;
    for (int i = 0; i < n; ++i) {
      int b = body_[i];
      const mjtNum* c = d->xipos + 3 * b;
      double tr[Guideway::kProjection];
      const mjtNum* st = state + kStatesPerTire * i;
      double* nx_state = next_.data() + kStatesPerTire * i;
      bool ok = guideway_->Project(c[0], c[1], c[2], st[2], static_cast<int>(st[3]), tr);
      double rough = 0, slope = 0;
      if (ok) ok = guideway_->Roughness(surface_[i], tr[0], &rough, &slope);
      if (!ok) {
        if (status_ < 0) status_ = i;
        for (int k = 0; k < kBlocks; ++k) at(k, i) = 0.0;
        for (int k = 0; k < kStatesPerTire; ++k) nx_state[k] = st[k];
        continue;
      }
      double s = tr[0], yc = tr[1], zc = tr[2], kap = tr[4], cant_rate = tr[6];
      double cc = tr[10], sc = tr[11];  // the cant's cosine and sine
      double t[3], ey[3], ez[3];
      Guideway::TrackAxes(tr, t, ey, ez);
      const mjtNum* w = d->cvel + 6 * b;
      double v[3];
      PointVelocity(m, d, b, c, v);
      double sdot = (v[0] * t[0] + v[1] * t[1]) / (1.0 - kap * (cc * yc - sc * zc));
      double ydot = v[0] * ey[0] + v[1] * ey[1] + v[2] * ey[2] + sdot * cant_rate * zc;
      double zdot = v[0] * ez[0] + v[1] * ez[1] + v[2] * ez[2] - sdot * cant_rate * yc;
      double nrm[3], gap, gap_rate, dn[3];
      bool running = group_[i] == 0;
      double sd = side_[i];
      if (running) {
        for (int k = 0; k < 3; ++k) nrm[k] = ez[k];
        gap = zc - offset_[i] - rough;
        gap_rate = zdot - slope * sdot;
      } else {
        for (int k = 0; k < 3; ++k) nrm[k] = sd * ey[k];
        gap = sd * yc - offset_[i] - rough;
        gap_rate = sd * ydot - slope * sdot;
      }
      // spin axis in world and the rim point nearest the surface
      const mjtNum* R = d->xmat + 9 * b;
      const double* al = axis_.data() + 3 * i;
      double a[3] = {R[0] * al[0] + R[1] * al[1] + R[2] * al[2],
                     R[3] * al[0] + R[4] * al[1] + R[5] * al[2],
                     R[6] * al[0] + R[7] * al[1] + R[8] * al[2]};
      double an = a[0] * nrm[0] + a[1] * nrm[1] + a[2] * nrm[2];
      double q = std::sqrt(std::max(1.0 - an * an, 1e-12));
      // rate of a . n: the axis turns with the wheel (omega x a), the normal with the
      // track frame along s (dez/ds = kappa sin(cant) t - cant' ey,
      // dey/ds = -kappa cos(cant) t + cant' ez)
      double omega[3] = {w[0], w[1], w[2]}, wa[3];
      Cross(omega, a, wa);
      for (int k = 0; k < 3; ++k) {
        dn[k] = running ? sdot * (kap * sc * t[k] - cant_rate * ey[k])
                        : sd * sdot * (-kap * cc * t[k] + cant_rate * ez[k]);
      }
      double an_rate = wa[0] * nrm[0] + wa[1] * nrm[1] + wa[2] * nrm[2] + a[0] * dn[0] +
                       a[1] * dn[1] + a[2] * dn[2];
      double delta = radius_[i] * q - gap;
      if (delta > max_deflection_[i] && status_ < 0) status_ = n + i;
      double delta_rate = -radius_[i] * an * an_rate / q - gap_rate;
      // direction from the centre to the contact, in the wheel plane
      double rho = gap / q, p[3];
      for (int k = 0; k < 3; ++k) p[k] = c[k] + rho * ((-nrm[k] + an * a[k]) / q);
      // rolling direction a x n, pointing along the travel direction
      double x[3], y[3];
      Cross(a, nrm, x);
      double xn = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
      if (x[0] * t[0] + x[1] * t[1] < 0.0) xn = -xn;
      for (int k = 0; k < 3; ++k) x[k] /= xn;
      Cross(nrm, x, y);
      // material velocity of the tire at the contact point
      double r[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]}, mv[3];
      Cross(omega, r, mv);
      double vp[3] = {v[0] + mv[0], v[1] + mv[1], v[2] + mv[2]};
      double v_lat = vp[0] * y[0] + vp[1] * y[1] + vp[2] * y[2];
      double v_long = -(vp[0] * x[0] + vp[1] * x[1] + vp[2] * x[2]);
      double v_roll = v[0] * x[0] + v[1] * x[1] + v[2] * x[2];
      // slip relaxation from the states of this step, then the tire model
      int grp = group_[i];
      double speed = std::fabs(v_roll);
      double sig_lat = sigma_[grp][0], sig_long = sigma_[grp][1];
      double ul, ux;
      if (sig_lat == sig_long) {
        RelaxSlips(speed / sig_lat, dt, st[0], v_lat, &ul, st[1], v_long, &ux);
      } else {
        ul = RelaxSlip(st[0], v_lat, speed / sig_lat, dt);
        ux = RelaxSlip(st[1], v_long, speed / sig_long, dt);
      }
      double alpha = std::atan(ul / sig_lat), kappa = ux / sig_long;
      TireOutput f = model_[grp]->forces(params_[grp].data(), delta, delta_rate, alpha, kappa);
      // a tire that lifts off forgets its slip (Chrono does the same)
      nx_state[0] = f.contact ? ul : 0.0;
      nx_state[1] = f.contact ? ux : 0.0;
      nx_state[2] = s;
      nx_state[3] = tr[7];
      if (!tangential_) f.Fx = f.Fy = f.Mz = 0.0;
      double F[3], M[3];
      for (int k = 0; k < 3; ++k) {
        F[k] = f.Fn * nrm[k] + f.Fx * x[k] + f.Fy * y[k];
        M[k] = f.Mz * nrm[k];
      }
      ApplyForce(m, d, b, p, F, M);
      at(kFn, i) = f.Fn;
      at(kFx, i) = f.Fx;
      at(kFy, i) = f.Fy;
      at(kMz, i) = f.Mz;
      at(kDelta, i) = delta;
      at(kAlpha, i) = alpha;
      at(kKappa, i) = kappa;
      at(kContact, i) = f.contact ? 1.0 : 0.0;
      at(kStation, i) = s;
      at(kRate, i) = delta_rate;
      at(kVLat, i) = v_lat;
      at(kVLong, i) = v_long;
      at(kVRoll, i) = v_roll;
      for (int k = 0; k < 3; ++k) {
        at(kFrame + k, i) = p[k];
        at(kFrame + 3 + k, i) = nrm[k];
        at(kFrame + 6 + k, i) = x[k];
        at(kFrame + 9 + k, i) = y[k];
      }
    }
    out[kBlocks * n] = status_;
  }
  // the sensor call writes nothing: the passive call wrote this step's values, and
  // nothing writes the plugin's sensordata in between
}

void GuidewayContact::Advance(const mjModel* m, mjData* d, int instance) const {
  StoreState(m, d, instance, next_.data(), static_cast<int>(next_.size()));
}

void GuidewayContact::RegisterPlugin() {
  mjpPlugin plugin = PassiveSensor<GuidewayContact>(kAttributes);
  // nstate and nsensordata grow with the number of tires
  plugin.nstate = +[](const mjModel* m, int instance) {
    const char* wheels = mj_getPluginConfig(m, instance, kAttrWheels);
    return wheels ? kStatesPerTire * static_cast<int>(Words(wheels).size()) : 0;
  };
  plugin.nsensordata = +[](const mjModel* m, int instance, int) {
    const char* wheels = mj_getPluginConfig(m, instance, kAttrWheels);
    return wheels ? kBlocks * static_cast<int>(Words(wheels).size()) + 1 : 1;
  };
  RegisterStateful<GuidewayContact>(&plugin);
}

}  // namespace monorail
