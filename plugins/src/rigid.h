// Rigid-body helpers on MuJoCo's com-based quantities, shared by the force plugins.
//
// d->cvel[6 b] is body b's spatial velocity [angular, linear], the linear part taken at
// the centre of mass of its root's subtree (d->subtree_com of m->body_rootid[b]).
#ifndef MONORAIL_PLUGINS_RIGID_H_
#define MONORAIL_PLUGINS_RIGID_H_

#include <mujoco/mujoco.h>

namespace monorail {

// World velocity [m/s] of the world point p moving with body b.
inline void PointVelocity(const mjModel* m, const mjData* d, int b, const mjtNum p[3],
                          mjtNum v[3]) {
  const mjtNum* c = d->subtree_com + 3 * m->body_rootid[b];
  const mjtNum* w = d->cvel + 6 * b;
  mjtNum ax = p[0] - c[0], ay = p[1] - c[1], az = p[2] - c[2];
  v[0] = w[3] + w[1] * az - w[2] * ay;
  v[1] = w[4] + w[2] * ax - w[0] * az;
  v[2] = w[5] + w[0] * ay - w[1] * ax;
}

// The force f [N] acting at world point p on body b, and the moment t [N m]: their
// generalised force J_p' f + J_r' t is added to d->qfrc_passive, what mj_applyFT adds.
// Only the dofs on b's chain to the world are touched: the column of dof j in com-based
// coordinates is d->cdof[6 j] = [angular, linear at the root's subtree COM c], so dof j
// takes cdof_j . [t + (p - c) x f, f] (mj_applyFT builds the dense 6 x nv Jacobian and
// multiplies it: about 4x the work for a wheel's seven dofs out of 38).
inline void ApplyForce(const mjModel* m, mjData* d, int b, const mjtNum p[3],
                       const mjtNum f[3], const mjtNum t[3]) {
  while (b > 0 && !m->body_dofnum[b]) b = m->body_parentid[b];  // welded: the parent's dofs
  if (b <= 0) return;  // the world takes it
  const mjtNum* c = d->subtree_com + 3 * m->body_rootid[b];
  mjtNum r[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  mjtNum w[6] = {t[0] + r[1] * f[2] - r[2] * f[1], t[1] + r[2] * f[0] - r[0] * f[2],
                 t[2] + r[0] * f[1] - r[1] * f[0], f[0], f[1], f[2]};
  for (int j = m->body_dofadr[b] + m->body_dofnum[b] - 1; j >= 0; j = m->dof_parentid[j]) {
    const mjtNum* s = d->cdof + 6 * j;
    d->qfrc_passive[j] +=
        s[0] * w[0] + s[1] * w[1] + s[2] * w[2] + s[3] * w[3] + s[4] * w[4] + s[5] * w[5];
  }
}

// The sensor of plugin instance `instance`, or -1.
inline int InstanceSensor(const mjModel* m, int instance) {
  for (int i = 0; i < m->nsensor; ++i) {
    if (m->sensor_plugin[i] == instance) return i;
  }
  return -1;
}

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_RIGID_H_
