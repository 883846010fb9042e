// Rotations the IK chains share (see geometry.h).
#include "ik/geometry.h"

namespace a2b::ik {

Quat swing(const Vec3& from, const Vec3& to) {
  const double nf = from.squaredNorm(), nt = to.squaredNorm();
  if (nf < kEps * kEps || nt < kEps * kEps) return Quat::Identity();
  // q = (|a||b| + a·b, a × b), normalised: the half-angle rotation, no trigonometry.
  const double w = std::sqrt(nf * nt) + from.dot(to);
  if (w < 1e-9 * std::sqrt(nf * nt)) return Quat::FromTwoVectors(from, to).normalized();  // opposite: any axis
  const Vec3 c = from.cross(to);
  return Quat(w, c.x(), c.y(), c.z()).normalized();
}

Quat clamp_rotation(const Quat& q_in, double max_swing, double max_twist) {
  Quat q = q_in.w() < 0 ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const double tn = std::sqrt(q.w() * q.w() + q.y() * q.y());
  Quat twist = tn > 1e-12 ? Quat(q.w() / tn, 0, q.y() / tn, 0) : Quat::Identity();
  Quat sw = (q * twist.conjugate()).normalized();
  const double ta = angle_of(twist), sa = angle_of(sw);
  if (ta > max_twist) twist = fraction(twist, max_twist / ta);
  if (sa > max_swing) sw = fraction(sw, max_swing / sa);
  return (sw * twist).normalized();
}

Quat frame_rotation(const Vec3& v0, const Vec3& d0, const Vec3& v1, const Vec3& d1) {
  auto frame = [](const Vec3& v, const Vec3& d, Eigen::Matrix3d& f) {
    const double n = v.norm();
    if (n < kEps) return false;
    const Vec3 e1 = v / n;
    Vec3 e2 = d - e1 * d.dot(e1);
    if (e2.norm() < 1e-6 * std::max(1.0, d.norm())) return false;
    e2.normalize();
    f.col(0) = e1;
    f.col(1) = e2;
    f.col(2) = e1.cross(e2);
    return true;
  };
  Eigen::Matrix3d f0, f1;
  if (!frame(v0, d0, f0) || !frame(v1, d1, f1)) return swing(v0, v1);
  return Quat(Eigen::Matrix3d(f1 * f0.transpose())).normalized();
}

}  // namespace a2b::ik
