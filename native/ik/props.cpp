// The instrument and props, paper §5 "violin and bow": props are carried by a
// bone (the violin on the chin, the bow in the right hand) and aimed by a
// look-at — the violin at the left hand, the bow at the bridge — with an up
// vector from a bone, as the rig's props say; static props (the piano) stay at
// rest.
#include "ik/geometry.h"

namespace a2b::ik {

Vec3 prop_point(const rig::Rig& rig, const Pose& pose, int prop, const Vec3& local) {
  const PropPose& pp = pose.props[prop];
  return pp.location + pp.rotation * local;
}

void place_props(const rig::Rig& rig, Pose& pose) {
  pose.props.assign(rig.props.size(), PropPose{});
  for (size_t i = 0; i < rig.props.size(); ++i) {
    const rig::Prop& p = rig.props[i];
    if (!p.animated) continue;
    const Vec3 origin = point(rig, pose, p.attach);
    const Vec3 target = p.aim_prop >= 0 ? prop_point(rig, pose, p.aim_prop, rig.props[p.aim_prop].points.at(p.aim_prop_point))
                                        : point(rig, pose, p.aim_bone);
    const Vec3 up_hint = pose.rot[p.up_bone] * p.up_local;
    Vec3 dir = target - origin;
    PropPose& out = pose.props[i];
    out.location = origin;
    if (dir.norm() < 1e-6) {  // degenerate: keep the bone-carried orientation
      out.rotation = frame_rotation(p.axis, p.up, pose.rot[p.up_bone] * (rig.bones[p.up_bone].rest.conjugate() * Vec3::UnitY()), up_hint);
      continue;
    }
    out.rotation = frame_rotation(p.axis, p.up, dir, up_hint);
  }
}

}  // namespace a2b::ik
