#include "guideway.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "config.h"

namespace monorail {

namespace {

struct File {
  std::FILE* f;
  explicit File(const std::string& path) : f(std::fopen(path.c_str(), "rb")) {}
  ~File() {
    if (f) std::fclose(f);
  }
};

template <typename T>
bool Read(std::FILE* f, T* out, size_t n) {
  return std::fread(out, sizeof(T), n, f) == n;
}

}  // namespace

std::shared_ptr<const Guideway> Guideway::Load(const std::string& path, std::string* error) {
  File file(path);
  auto fail = [&](const std::string& why) {
    *error = "guideway file '" + path + "': " + why;
    return std::shared_ptr<const Guideway>();
  };
  if (!file.f) return fail("cannot be opened (missing?)");
  char magic[8];
  uint32_t header[4];  // version, nodes, gauss points, surfaces
  uint64_t n_rough;
  double rough[2];
  if (!Read(file.f, magic, 8) || std::memcmp(magic, kMagic, 8) != 0) {
    return fail("not a monorail-sim guideway file");
  }
  if (!Read(file.f, header, 4)) return fail("truncated header");
  if (header[0] != kVersion) {
    return fail("format version " + std::to_string(header[0]) + ", this library reads " +
                std::to_string(kVersion) + ": write it again with this monorail-sim");
  }
  if (!Read(file.f, &n_rough, 1) || !Read(file.f, rough, 2)) return fail("truncated header");
  std::shared_ptr<Guideway> g(new Guideway());
  g->n_nodes_ = static_cast<int>(header[1]);
  g->n_surfaces_ = static_cast<int>(header[3]);
  g->n_rough_ = static_cast<long>(n_rough);
  g->rough_s0_ = rough[0];
  g->rough_ds_ = rough[1];
  if (g->n_nodes_ < 2 || header[2] < 1 || header[2] > 64 || g->n_surfaces_ != 6 ||
      g->n_rough_ < 2 || !(g->rough_ds_ > 0) || !std::isfinite(g->rough_s0_)) {
    return fail("header out of range");
  }
  g->nodes_.resize(static_cast<size_t>(kRows) * g->n_nodes_);
  g->gx_.resize(header[2]);
  g->gw_.resize(header[2]);
  size_t nr = static_cast<size_t>(g->n_surfaces_) * g->n_rough_;
  g->rz_.resize(nr);
  g->rdz_.resize(nr);
  if (!Read(file.f, g->nodes_.data(), g->nodes_.size()) ||
      !Read(file.f, g->gx_.data(), g->gx_.size()) ||
      !Read(file.f, g->gw_.data(), g->gw_.size()) || !Read(file.f, g->rz_.data(), nr) ||
      !Read(file.f, g->rdz_.data(), nr)) {
    return fail("truncated");
  }
  char extra;
  if (std::fread(&extra, 1, 1, file.f) != 0) return fail("longer than its header says");
  for (double v : g->nodes_) {
    if (!std::isfinite(v)) return fail("non-finite alignment node");
  }
  for (int k = 1; k < g->n_nodes_; ++k) {
    if (!(g->node(0, k) > g->node(0, k - 1))) return fail("stations not increasing");
  }
  g->Trigonometry();
  g->ClothoidTable();
  return g;
}

std::shared_ptr<const Guideway> Guideway::Straight(double x0, double length) {
  std::shared_ptr<Guideway> g(new Guideway());
  g->n_nodes_ = 2;
  g->n_surfaces_ = 6;
  g->n_rough_ = 2;
  g->rough_s0_ = 0.0;
  g->rough_ds_ = length;
  g->nodes_.assign(static_cast<size_t>(kRows) * 2, 0.0);
  g->nodes_[1] = length;          // s
  g->nodes_[2] = x0;              // x
  g->nodes_[3] = x0 + length;
  g->gx_ = {0.0};                 // heading is constant: one point integrates exactly
  g->gw_ = {2.0};
  g->rz_.assign(12, 0.0);
  g->rdz_.assign(12, 0.0);
  g->Trigonometry();
  g->ClothoidTable();
  return g;
}

void SmallAngle(double d, double* c, double* s) {
  if (!(std::fabs(d) <= 0.05)) {
    *c = std::cos(d);
    *s = std::sin(d);
    return;
  }
  // Estrin's scheme in q = d^2, three multiplications deep: libm's sincos (its range
  // reduction) and a Horner chain each cost as much as the rest of a pose
  double q = d * d, q2 = q * q, q4 = q2 * q2;
  *c = (1.0 - 0.5 * q) + q2 * (1.0 / 24 - q * (1.0 / 720)) + q4 * (1.0 / 40320);
  *s = d * ((1.0 - q * (1.0 / 6)) + q2 * (1.0 / 120 - q * (1.0 / 5040)) + q4 * (1.0 / 362880));
}

int Guideway::Locate(double s, int k) const {
  int m = n_nodes_;
  if (k < 0) k = 0;
  if (k > m - 2) k = m - 2;
  while (k > 0 && s < node(0, k)) --k;
  while (k < m - 2 && s >= node(0, k + 1)) ++k;
  return k;
}

void Guideway::Trigonometry() {
  for (int k = 0; k < n_nodes_; ++k) {
    cos_h_.push_back(std::cos(node(3, k)));
    sin_h_.push_back(std::sin(node(3, k)));
    cos_cant_.push_back(std::cos(node(6, k)));
    sin_cant_.push_back(std::sin(node(6, k)));
  }
}

void Guideway::PlanePose(int k, double u, double* x, double* y, double* h, double* ch,
                         double* sh) const {
  double h0 = node(3, k), c0 = node(4, k), dc = node(5, k);
  if (dc == 0.0) {
    // straight or circle: the heading is linear in u and the chord has a closed form,
    // 2 sin(c u / 2) / c along the mean heading h0 + c u / 2 (u itself on a straight);
    // the mean heading's and the end heading's cosine and sine by the angle sum from
    // the node's, so one sincos serves all
    double c_h0 = cos_h_[k], s_h0 = sin_h_[k];
    *h = h0 + u * c0;
    if (c0 == 0.0) {
      *x = node(1, k) + u * c_h0;
      *y = node(2, k) + u * s_h0;
      *ch = c_h0;
      *sh = s_h0;
      return;
    }
    double half = 0.5 * c0 * u, s_half = std::sin(half), c_half = std::cos(half);
    double chord = s_half / (0.5 * c0);
    double c_mean = c_h0 * c_half - s_h0 * s_half, s_mean = s_h0 * c_half + c_h0 * s_half;
    *x = node(1, k) + chord * c_mean;
    *y = node(2, k) + chord * s_mean;
    *ch = c_mean * c_half - s_mean * s_half;
    *sh = s_mean * c_half + c_mean * s_half;
    return;
  }
  // a clothoid: from the tabulated pose at the multiple of kShortStep below u (small
  // turns where the interval's whole quadrature took 9 sincos)
  long j = static_cast<long>(std::floor(u / kShortStep));
  long rows = table_first_[k + 1] - table_first_[k];
  if (j < 0) j = 0;
  if (j > rows - 1) j = rows - 1;
  *x = table_x_[table_first_[k] + j];
  *y = table_y_[table_first_[k] + j];
  *ch = table_c_[table_first_[k] + j];
  *sh = table_s_[table_first_[k] + j];
  AdvancePose(k, j * kShortStep, u, x, y, h, ch, sh);
}

void Guideway::QuadraturePose(int k, double u, double* x, double* y) const {
  double sx = 0.0, sy = 0.0;
  for (size_t i = 0; i < gx_.size(); ++i) {
    double th = Heading(k, 0.5 * u * (1.0 + gx_[i]));
    sx += gw_[i] * std::cos(th);
    sy += gw_[i] * std::sin(th);
  }
  *x = node(1, k) + 0.5 * u * sx;
  *y = node(2, k) + 0.5 * u * sy;
}

void Guideway::ClothoidTable() {
  // table_first_ has a row per node and one more: rows of node k are
  // [table_first_[k], table_first_[k + 1]); none for straights, circles and the last node
  table_first_.assign(static_cast<size_t>(n_nodes_) + 1, 0);
  for (int k = 0; k < n_nodes_; ++k) {
    table_first_[k] = static_cast<long>(table_x_.size());
    if (k == n_nodes_ - 1 || node(5, k) == 0.0) continue;
    double span = node(0, k + 1) - node(0, k);
    long rows = static_cast<long>(std::floor(span / kShortStep)) + 1;
    for (long j = 0; j < rows; ++j) {
      double x, y;
      QuadraturePose(k, j * kShortStep, &x, &y);
      double h = Heading(k, j * kShortStep);
      table_x_.push_back(x);
      table_y_.push_back(y);
      table_c_.push_back(std::cos(h));
      table_s_.push_back(std::sin(h));
    }
  }
  table_first_[n_nodes_] = static_cast<long>(table_x_.size());
}

void Guideway::AdvancePose(int k, double u0, double u1, double* x, double* y, double* h,
                           double* ch, double* sh) const {
  constexpr double kNode = 0.7745966692414834;  // sqrt(3/5)
  constexpr double kWeight[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double c0 = node(4, k), dc = node(5, k);
  double half = 0.5 * (u1 - u0), mid = 0.5 * (u0 + u1);
  double t[3] = {mid - half * kNode, mid, mid + half * kNode};
  // headings as turns from the one at u0, h(t) - h(u0) = (t - u0) (c0 + dc (t + u0) / 2),
  // small angles whose cosines and sines turn the pose's (SmallAngle: no sincos)
  double c = *ch, s = *sh, sx = 0.0, sy = 0.0;
  for (int i = 0; i < 3; ++i) {
    double cd, sd;
    SmallAngle((t[i] - u0) * (c0 + 0.5 * dc * (t[i] + u0)), &cd, &sd);
    sx += kWeight[i] * (c * cd - s * sd);
    sy += kWeight[i] * (s * cd + c * sd);
  }
  *x += half * sx;
  *y += half * sy;
  *h = Heading(k, u1);
  double cd, sd;
  SmallAngle((u1 - u0) * (c0 + 0.5 * dc * (u1 + u0)), &cd, &sd);
  *ch = c * cd - s * sd;
  *sh = s * cd + c * sd;
}

void Guideway::NudgePose(int k, double u0, double du, double* x, double* y, double* h,
                         double* ch, double* sh) const {
  double kap = node(4, k) + node(5, k) * (u0 + 0.5 * du);  // the mean curvature over du
  double c = *ch, s = *sh, dh = kap * du;
  *x += du * (c - 0.5 * dh * s);  // the chord along the mean heading, to second order
  *y += du * (s + 0.5 * dh * c);
  *h = Heading(k, u0 + du);
  *ch = c - dh * s;
  *sh = s + dh * c;
}

bool Guideway::FootPoint(double px, double py, double* s, int* k) const {
  int k0 = *k;
  double c0 = node(4, k0);
  if (node(5, k0) != 0.0) return false;  // a clothoid: Newton
  double ch = cos_h_[k0], sh = sin_h_[k0];
  double dx = px - node(1, k0), dy = py - node(2, k0);
  double ds = dx * ch + dy * sh;  // along the tangent of a straight
  if (c0 != 0.0) {
    // on a circle: the angle at the centre from the node to the point, with the node
    // seen from the centre at n = (sin h0, -cos h0) / c0
    double rx = sh / c0, ry = -ch / c0, qx = dx + rx, qy = dy + ry;
    ds = std::atan2(rx * qy - ry * qx, rx * qx + ry * qy) / c0;
  }
  double foot = node(0, k0) + ds;
  if (!(foot >= 0.0 && foot <= length())) return false;
  int k1 = Locate(foot, k0);
  // the same straight or circle all the way from node k0 to the foot's interval
  for (int j = std::min(k0, k1); j <= std::max(k0, k1); ++j) {
    if (node(5, j) != 0.0 || node(4, j) != c0) return false;
  }
  *s = foot;
  *k = k1;
  return true;
}

bool Guideway::Project(double px, double py, double pz, double s_guess, int k_guess,
                       double out[kProjection]) const {
  int m = n_nodes_;
  double s_end = node(0, m - 1);
  double s = std::min(std::max(s_guess, 0.0), s_end);
  int k = Locate(s, s_guess < 0 ? 0 : k_guess);
  bool ok = FootPoint(px, py, &s, &k);
  double x, y, h, ch, sh;
  // the pose in hand, of interval kp at offset up: on a clothoid Newton's next pose moves
  // on from it by a short rule (AdvancePose) instead of the interval's whole quadrature
  int kp = -1;
  double up = 0.0;
  auto pose_at = [&](int kk, double u) {
    if (kk == kp && node(5, kk) != 0.0 && std::fabs(u - up) <= kNudge) {
      NudgePose(kk, up, u - up, &x, &y, &h, &ch, &sh);
    } else if (kk == kp && node(5, kk) != 0.0 && std::fabs(u - up) <= kShortStep) {
      AdvancePose(kk, up, u, &x, &y, &h, &ch, &sh);
    } else {
      PlanePose(kk, u, &x, &y, &h, &ch, &sh);
    }
    kp = kk;
    up = u;
  };
  for (int it = 0; !ok && it < 30; ++it) {
    k = Locate(s, k);
    double u = s - node(0, k);
    pose_at(k, u);
    double kap = node(4, k) + node(5, k) * u;
    double dx = px - x, dy = py - y;
    double f = dx * ch + dy * sh;
    // d/ds of (p - c).t = -1 + kappa (p - c).n_plan, n_plan = (-sin, cos)
    double df = -1.0 + kap * (-dx * sh + dy * ch);
    if (df > -0.1) df = -0.1;
    double step = -f / df;
    if (step > 2.0) {
      step = 2.0;
    } else if (step < -2.0) {
      step = -2.0;
    }
    double s_new = s + step;
    if (!(s_new >= 0.0 && s_new <= s_end)) return false;  // NaN fails too
    s = s_new;
    // converged: Newton's next step would be below |f''/ (2 f')| step^2, under 1e-16 m
    // for |step| < kNudge at any curvature and lateral offset of a tire
    if (std::fabs(step) < kNudge) {
      ok = true;
      break;
    }
  }
  k = Locate(s, k);
  double u = s - node(0, k);
  pose_at(k, u);
  double cant = node(6, k) + node(7, k) * u;
  double dx = px - x, dy = py - y;
  bool level = node(7, k) == 0.0;  // constant cant: the node's cosine and sine
  double cc = level ? cos_cant_[k] : std::cos(cant), sc = level ? sin_cant_[k] : std::sin(cant);
  // canted frame axes: ey = (-sh cc, ch cc, sc), ez = (sh sc, -ch sc, cc)
  out[0] = s;
  out[1] = -dx * sh * cc + dy * ch * cc + pz * sc;
  out[2] = dx * sh * sc - dy * ch * sc + pz * cc;
  out[3] = h;
  out[4] = node(4, k) + node(5, k) * u;
  out[5] = cant;
  out[6] = node(7, k);
  out[7] = k;
  out[8] = ch;
  out[9] = sh;
  out[10] = cc;
  out[11] = sc;
  return ok;
}

bool Guideway::Roughness(int surface, double s, double* h, double* g) const {
  long last = n_rough_ - 1;
  double x = (s - rough_s0_) / rough_ds_;
  if (!(x >= 0.0 && x <= static_cast<double>(last))) return false;
  long j = static_cast<long>(x);
  if (j > last - 1) j = last - 1;
  double t = x - j, t2 = t * t, t3 = t2 * t, ds = rough_ds_;
  const double* z = rz_.data() + surface * n_rough_;
  const double* d = rdz_.data() + surface * n_rough_;
  double z0 = z[j], z1 = z[j + 1], d0 = d[j], d1 = d[j + 1];
  *h = (2 * t3 - 3 * t2 + 1) * z0 + (t3 - 2 * t2 + t) * ds * d0 + (3 * t2 - 2 * t3) * z1 +
       (t3 - t2) * ds * d1;
  *g = 6 * (t2 - t) * z0 / ds + (3 * t2 - 4 * t + 1) * d0 + 6 * (t - t2) * z1 / ds +
       (3 * t2 - 2 * t) * d1;
  return true;
}

std::shared_ptr<const Guideway> Guideway::Configured(Config* c) {
  bool has_file = c->Has(kFileAttribute), has_straight = c->Has(kStraightAttribute);
  if (has_file == has_straight) {
    c->Fail(kFileAttribute, std::string("give either ") + kFileAttribute + " or " +
                                kStraightAttribute);
  }
  if (!c->ok()) return nullptr;
  if (has_straight) {
    std::vector<double> beam = c->Numbers(kStraightAttribute, 2, -1e7, 1e7);
    if (c->ok() && !(beam[1] > 0)) c->Fail(kStraightAttribute, "length must be > 0");
    return c->ok() ? Straight(beam[0], beam[1]) : nullptr;
  }
  std::string error;
  std::shared_ptr<const Guideway> g = Load(c->Text(kFileAttribute), &error);
  if (!g) c->Fail(kFileAttribute, error);
  return g;
}

}  // namespace monorail
