// Meshes from rig shapes (see mesh.h).
#include "export/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/error.h"

namespace a2b::exporter {

using rig::Vec3;

void MeshData::vertex(const Vec3& p, const Vec3& n, int joint) {
  for (int i = 0; i < 3; ++i) pos.push_back(static_cast<float>(p[i]));
  Vec3 u = n.norm() > 1e-12 ? Vec3(n.normalized()) : Vec3::UnitY();
  for (int i = 0; i < 3; ++i) nrm.push_back(static_cast<float>(u[i]));
  joints.push_back(static_cast<uint8_t>(std::max(joint, 0)));
}

namespace {

// A surface of revolution around the segment a→b: `profile` gives (axial
// offset from a along the axis, radius, normal's axial component) per ring.
void lathe(MeshData& m, const Vec3& a, const Vec3& b, const std::vector<std::array<double, 3>>& rings, int joint,
           int segments = 12) {
  Vec3 axis = b - a;
  if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
  axis.normalize();
  Vec3 t = std::fabs(axis.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 e1 = axis.cross(t).normalized(), e2 = axis.cross(e1);
  const uint32_t start = m.base();
  for (const auto& r : rings)
    for (int s = 0; s < segments; ++s) {
      const double ang = 2 * M_PI * s / segments;
      const Vec3 radial = std::cos(ang) * e1 + std::sin(ang) * e2;
      const double na = r[2], nr = std::sqrt(std::max(0.0, 1 - na * na));
      m.vertex(a + axis * r[0] + radial * r[1], radial * nr + axis * na, joint);
    }
  for (size_t i = 0; i + 1 < rings.size(); ++i)
    for (int s = 0; s < segments; ++s) {
      const uint32_t p = start + i * segments + s, q = start + i * segments + (s + 1) % segments;
      const uint32_t p2 = p + segments, q2 = q + segments;
      m.idx.insert(m.idx.end(), {p, q, q2, p, q2, p2});
    }
}

void capsule(MeshData& m, const Vec3& a, const Vec3& b, double r0, double r1, int joint) {
  const double L = (b - a).norm();
  std::vector<std::array<double, 3>> rings;
  const int cap = 4;
  for (int i = 0; i <= cap; ++i) {  // the head's hemisphere, from its pole
    const double th = M_PI / 2 * (1 - double(i) / cap);
    rings.push_back({-r0 * std::sin(th), std::max(r0 * std::cos(th), 1e-4 * r0), -std::sin(th)});
  }
  for (int i = 0; i <= cap; ++i) {
    const double th = M_PI / 2 * double(i) / cap;
    rings.push_back({L + r1 * std::sin(th), std::max(r1 * std::cos(th), 1e-4 * r1), std::sin(th)});
  }
  lathe(m, a, b, rings, joint);
}

void cylinder(MeshData& m, const Vec3& a, const Vec3& b, double r, int joint) {
  const double L = (b - a).norm();
  lathe(m, a, b, {{0, 1e-5, -1}, {0, r, -1}, {0, r, 0}, {L, r, 0}, {L, r, 1}, {L, 1e-5, 1}}, joint, 10);
}

void ellipsoid(MeshData& m, const Vec3& c, const Vec3& radii, int joint) {
  const int rings = 10, segs = 14;
  const uint32_t start = m.base();
  for (int i = 0; i <= rings; ++i) {
    const double th = M_PI * i / rings;
    for (int s = 0; s < segs; ++s) {
      const double ph = 2 * M_PI * s / segs;
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const Vec3 p = c + u.cwiseProduct(radii);
      m.vertex(p, u.cwiseQuotient(radii), joint);
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int s = 0; s < segs; ++s) {
      const uint32_t p = start + i * segs + s, q = start + i * segs + (s + 1) % segs;
      m.idx.insert(m.idx.end(), {p, p + segs, q + segs, p, q + segs, q});
    }
}

void box(MeshData& m, const Vec3& c, const Vec3& size, int joint) {
  const Vec3 h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      Vec3 n = Vec3::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const uint32_t start = m.base();
      for (int k = 0; k < 4; ++k) {
        Vec3 p = c;
        p[axis] += sign * h[axis];
        p[u] += ((k == 1 || k == 2) ? 1 : -1) * h[u];
        p[v] += (k >= 2 ? 1 : -1) * h[v];
        m.vertex(p, n, joint);
      }
      if (sign > 0)
        m.idx.insert(m.idx.end(), {start, start + 1, start + 2, start, start + 2, start + 3});
      else
        m.idx.insert(m.idx.end(), {start, start + 2, start + 1, start, start + 3, start + 2});
    }
}

}  // namespace

void add_shape(std::map<std::string, MeshData>& by_material, const rig::Rig& rig, const rig::Shape& s, int joint) {
  switch (s.kind) {
    case rig::Shape::Capsule: capsule(by_material[s.material], s.a, s.b, s.r0, s.r1, joint); break;
    case rig::Shape::Ellipsoid: ellipsoid(by_material[s.material], s.a, s.b, joint); break;
    case rig::Shape::Box: box(by_material[s.material], s.a, s.b, joint); break;
    case rig::Shape::Cylinder: cylinder(by_material[s.material], s.a, s.b, s.r0, joint); break;
    case rig::Shape::Keys:
      if (!rig.keyboard) throw RigError(rig.path + ": a 'keys' shape needs the rig's keyboard");
      for (const auto& k : rig.keyboard->layout())
        box(by_material[k.black ? s.material2 : s.material], k.centre, k.size, joint);
      break;
  }
}

std::map<std::string, MeshData> mannequin_mesh(const rig::Rig& rig) {
  std::map<std::string, MeshData> body;
  for (const rig::Shape& s : rig.mesh) add_shape(body, rig, s, s.bone);
  return body;
}

std::map<std::string, MeshData> prop_mesh(const rig::Rig& rig, int prop) {
  std::map<std::string, MeshData> parts;
  for (const rig::Shape& s : rig.props.at(static_cast<size_t>(prop)).shapes) add_shape(parts, rig, s, 0);
  return parts;
}

}  // namespace a2b::exporter
