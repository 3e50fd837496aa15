// The analytic guideway of a scenario, read from the file the Python side writes
// (monorail_sim/track/guideway_file.py): alignment nodes with cant and warp, the
// Gauss-Legendre rule of the clothoid quadrature, and the roughness tables of the six beam
// surfaces. The same rules as monorail_sim/track/alignment.py and roughness.py.
//
// Frames: world z up; track frame at station s: x along the track, y to the left, z up,
// canted by the signed cant angle (roll about x, positive raising the left side).
#ifndef MONORAIL_PLUGINS_GUIDEWAY_H_
#define MONORAIL_PLUGINS_GUIDEWAY_H_

#include <memory>
#include <string>
#include <vector>

namespace monorail {

// The cosine and sine of an angle d [rad]: for |d| <= 0.05 (the turn of a clothoid's
// heading over a table step at radii down to 10 m) by their Taylor series to d^8 and d^9
// (the first term left out below 3e-20), otherwise std::cos and std::sin.
void SmallAngle(double d, double* c, double* s);

class Config;

class Guideway {
 public:
  static constexpr char kMagic[8] = {'M', 'R', 'G', 'U', 'I', 'D', 'E', '\0'};
  static constexpr unsigned kVersion = 1;
  static constexpr int kRows = 8;  // s, x, y, heading, curvature, curvature_rate, cant, cant_rate
  // The attributes that name a plugin instance's guideway (Configured).
  static constexpr char kFileAttribute[] = "guideway_file";
  static constexpr char kStraightAttribute[] = "straight_beam_m";

  // Read a guideway file; null and a message naming the file and what is wrong.
  static std::shared_ptr<const Guideway> Load(const std::string& path, std::string* error);
  // A straight, level, smooth beam along world x from x0 [m], `length` [m] long (a test
  // beam that needs no file).
  static std::shared_ptr<const Guideway> Straight(double x0, double length);
  // The guideway of a plugin instance: exactly one of kFileAttribute (a file) and
  // kStraightAttribute ("x0 length" [m], Straight). Null after c->Fail on an error, or
  // when an earlier attribute had failed.
  static std::shared_ptr<const Guideway> Configured(Config* c);

  // Values of a projection (Project's out).
  static constexpr int kProjection = 12;
  // Project a world point: out = station s [m], y, z in the canted track frame [m],
  // heading [rad], curvature [1/m], cant [rad], cant rate [rad/m], node index, and the
  // cosine and sine of the heading and of the cant. In closed form on straights and
  // circles (FootPoint), else Newton from s_guess (node k_guess). False if Newton did not
  // converge or left the route.
  bool Project(double px, double py, double pz, double s_guess, int k_guess,
               double out[kProjection]) const;
  // The canted track axes at a projection (Project's out): the tangent t = (cos h, sin h,
  // 0), ey = (-sin h cos c, cos h cos c, sin c) and ez = (sin h sin c, -cos h sin c, cos c),
  // h the heading, c the cant.
  static void TrackAxes(const double tr[kProjection], double t[3], double ey[3],
                        double ez[3]) {
    double ch = tr[8], sh = tr[9], cc = tr[10], sc = tr[11];
    t[0] = ch;
    t[1] = sh;
    t[2] = 0.0;
    ey[0] = -sh * cc;
    ey[1] = ch * cc;
    ey[2] = sc;
    ez[0] = sh * sc;
    ez[1] = -ch * sc;
    ez[2] = cc;
  }
  // The foot point of (px, py) in closed form when the interval k of the start s and the
  // foot's lie on one straight or circle: s and k moved there, true; else false (Newton).
  bool FootPoint(double px, double py, double* s, int* k) const;
  // Height [m] and slope dz/ds of roughness row `surface` at station s; false outside.
  bool Roughness(int surface, double s, double* h, double* g) const;
  // Plan position x, y [m], heading h and its cosine and sine at offset u into interval k:
  // closed form on straights and circles; on a clothoid moved on (AdvancePose) from the
  // interval's tabulated pose at the multiple of kShortStep below u (ClothoidTable).
  void PlanePose(int k, double u, double* x, double* y, double* h, double* ch,
                 double* sh) const;
  // The plan pose at offset u1 into clothoid interval k, moved on from the pose (x, y and
  // the heading's cosine and sine ch, sh) at offset u0 by a 3-point Gauss-Legendre rule
  // over [u0, u1]: for |u1 - u0| <= kShortStep its error is below 1e-18 m at curvatures up
  // to 1/50 m (rule error ~ d^7 kappa^6 / 2e6).
  void AdvancePose(int k, double u0, double u1, double* x, double* y, double* h, double* ch,
                   double* sh) const;
  static constexpr double kShortStep = 0.5;  // [m]
  // The plan pose at offset u0 + du, |du| <= kNudge, from the pose at u0 by the tangent
  // and the heading's rate (error below kappa du^2 / 2, 1e-16 m at kappa = 1/50 m).
  void NudgePose(int k, double u0, double du, double* x, double* y, double* h, double* ch,
                 double* sh) const;
  static constexpr double kNudge = 1e-7;  // [m]
  int Locate(double s, int k) const;

  double length() const { return node(0, n_nodes_ - 1); }
  int n_nodes() const { return n_nodes_; }
  double node(int row, int k) const { return nodes_[row * n_nodes_ + k]; }
  // The plan heading [rad] at offset u into interval k: h0 + u (c0 + c' u / 2).
  double Heading(int k, double u) const {
    return node(3, k) + u * (node(4, k) + 0.5 * node(5, k) * u);
  }

 private:
  Guideway() = default;
  // The cosine and sine of each node's heading and cant (Trigonometry).
  void Trigonometry();
  // The plan pose at every multiple of kShortStep from u = 0 up to each clothoid
  // interval's length, by the file's Gauss-Legendre rule over [0, u] (QuadraturePose).
  void ClothoidTable();
  void QuadraturePose(int k, double u, double* x, double* y) const;
  int n_nodes_ = 0;
  int n_surfaces_ = 0;
  long n_rough_ = 0;
  double rough_s0_ = 0, rough_ds_ = 1;
  std::vector<double> nodes_, gx_, gw_, rz_, rdz_;
  std::vector<double> cos_h_, sin_h_, cos_cant_, sin_cant_;
  // rows of node k: [table_first_[k], table_first_[k + 1]) (none off a clothoid)
  std::vector<long> table_first_;
  std::vector<double> table_x_, table_y_, table_c_, table_s_;  // position, heading cos, sin
};

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_GUIDEWAY_H_
