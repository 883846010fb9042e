// _a2b.load_rig, _a2b.rig_meshes, _a2b.bake_poses: what the Blender add-on
// needs to build a performer and key a bake, computed by the core.
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "export/gltf.h"
#include "export/mesh.h"
#include "motion/motion.h"
#include "pipeline/pipeline.h"
#include "python/bindings.h"
#include "rig/rig.h"

namespace a2b::python {
namespace {

py::list vec3(const rig::Vec3& v) { return py::cast(std::vector<double>{v.x(), v.y(), v.z()}); }

py::dict bone_point(const rig::Rig& rig, const rig::BonePoint& p) {
  py::dict d;
  d["bone"] = p.bone >= 0 ? py::cast(rig.bones[p.bone].name) : py::none();
  d["rest"] = vec3(rig.rest_point(p));  // armature space, rest pose
  return d;
}

// The rig as plain Python data: bones (rest, Blender's head/tail/roll), the
// bones a bake animates, the props with their attachment and look-at points.
py::dict load_rig_dict(const std::string& path) {
  rig::Rig r;
  {
    py::gil_scoped_release release;
    r = rig::load_rig(path);
  }
  py::dict d;
  d["path"] = r.path;
  d["name"] = r.name;
  d["instrument"] = r.instrument;
  py::list bones;
  for (const rig::Bone& b : r.bones) {
    py::dict bone;
    bone["name"] = b.name;
    bone["parent"] = b.parent >= 0 ? py::cast(r.bones[b.parent].name) : py::none();
    bone["head"] = vec3(b.head);
    bone["tail"] = vec3(b.tail);
    bone["roll"] = b.roll;
    bone["rest"] = py::cast(std::vector<double>{b.rest.w(), b.rest.x(), b.rest.y(), b.rest.z()});  // armature space
    bones.append(bone);
  }
  d["bones"] = bones;
  py::list animated;
  for (int b : exporter::animated_bones(r)) animated.append(r.bones[b].name);
  d["animated"] = animated;
  py::list props;
  for (const rig::Prop& p : r.props) {
    py::dict prop;
    prop["name"] = p.name;
    prop["animated"] = p.animated;
    if (p.animated) {
      prop["attach"] = bone_point(r, p.attach);
      if (p.aim_prop >= 0) {
        py::dict aim;
        aim["prop"] = r.props[p.aim_prop].name;
        aim["point"] = p.aim_prop_point;
        aim["local"] = vec3(r.props[p.aim_prop].points.at(p.aim_prop_point));
        prop["aim"] = aim;
      } else {
        prop["aim"] = bone_point(r, p.aim_bone);
      }
      prop["axis"] = vec3(p.axis);
      prop["up"] = vec3(p.up);
    }
    py::dict points;
    for (const auto& [name, v] : p.points) points[py::str(name)] = vec3(v);
    prop["points"] = points;
    props.append(prop);
  }
  d["props"] = props;
  return d;
}

py::dict mesh_dict(std::map<std::string, exporter::MeshData>&& parts) {
  py::dict out;
  for (auto& [material, m] : parts) {
    py::dict part;
    const auto v = static_cast<py::ssize_t>(m.pos.size() / 3);
    const auto f = static_cast<py::ssize_t>(m.idx.size() / 3);
    part["positions"] = to_numpy(std::move(m.pos), {v, 3});
    part["normals"] = to_numpy(std::move(m.nrm), {v, 3});
    py::array_t<int32_t> joints(v), indices({f, py::ssize_t(3)});
    for (py::ssize_t i = 0; i < v; ++i) joints.mutable_at(i) = m.joints[i];
    for (py::ssize_t i = 0; i < f * 3; ++i) indices.mutable_data()[i] = static_cast<int32_t>(m.idx[i]);
    part["joints"] = joints;
    part["indices"] = indices;
    out[py::str(material)] = part;
  }
  return out;
}

// Meshes by object: "mannequin" (joints = bone indices) and each prop (in the
// prop's own frame when animated), each a dict material → arrays.
py::dict rig_meshes(const std::string& path) {
  const rig::Rig r = rig::load_rig(path);
  py::dict d;
  d["mannequin"] = mesh_dict(exporter::mannequin_mesh(r));
  for (size_t i = 0; i < r.props.size(); ++i) d[py::str(r.props[i].name)] = mesh_dict(exporter::prop_mesh(r, int(i)));
  return d;
}

py::dict bake_poses(const std::string& rig_path, std::vector<double> times, const std::string& audio,
                    const std::string& model, py::object keypoints, double smoothing_hz, int threads,
                    py::object progress, py::object bow) {
  pipeline::StreamOptions o;
  o.audio = audio;
  o.model = model;
  o.smoothing_hz = smoothing_hz;
  o.threads = threads;
  if (!keypoints.is_none()) {
    FloatArray k = keypoints.cast<FloatArray>();
    if (k.ndim() != 3 || k.shape(1) != 50 || k.shape(2) != 2)
      throw InvalidInput("bake_poses: keypoints must be an array [T, 50, 2]");
    o.keypoints.assign(k.data(), k.data() + k.size());
    if (o.keypoints.empty()) throw InvalidInput("bake_poses: the keypoint stream has no step");
  }
  // The violin's bow: planned from the sound for a model's keypoints, where
  // given keypoints put it (as a2b bake --bow).
  const std::string bow_from = bow.is_none() ? (keypoints.is_none() ? "sound" : "keypoints") : bow.cast<std::string>();
  if (bow_from != "sound" && bow_from != "keypoints")
    throw InvalidInput("bake_poses: bow must be 'sound' or 'keypoints', got '" + bow_from + "'");
  const bool bow_from_sound = bow_from == "sound";
  rig::Rig r;
  pipeline::KeypointStream stream;
  std::vector<ik::Pose> poses;
  {
    py::gil_scoped_release release;
    r = rig::load_rig(rig_path);
    o.plan_bow = bow_from_sound && r.instrument == "violin";
    // Stream 0 … 0.5, poses 0.55 … 1.
    auto report = [&progress](double f) {
      if (progress.is_none()) return;
      py::gil_scoped_acquire acquire;
      progress(f);
    };
    stream = pipeline::keypoint_stream(o, [&](double f, const char*) { report(f); });
    const pipeline::Frames frames = pipeline::frames_at_times(r, stream, times);
    poses = pipeline::solve(r, frames, /*local_only=*/true, [&](double f, const char*) { report(0.55 + 0.45 * f); });
    report(1.0);
  }
  const std::vector<int> animated = exporter::animated_bones(r);
  const auto F = static_cast<py::ssize_t>(poses.size());
  const auto B = static_cast<py::ssize_t>(animated.size());
  const auto P = static_cast<py::ssize_t>(r.props.size());
  std::vector<float> rotations(static_cast<size_t>(F * B * 4)), prop_loc(static_cast<size_t>(F * P * 3)),
      prop_rot(static_cast<size_t>(F * P * 4));
  for (py::ssize_t f = 0; f < F; ++f) {
    const ik::Pose& pose = poses[f];
    for (py::ssize_t b = 0; b < B; ++b) {
      const rig::Quat q = pose.local[animated[b]].normalized();
      float* o4 = rotations.data() + (f * B + b) * 4;
      o4[0] = float(q.w()), o4[1] = float(q.x()), o4[2] = float(q.y()), o4[3] = float(q.z());
    }
    for (py::ssize_t p = 0; p < P; ++p) {
      const ik::PropPose& pp = pose.props[p];
      for (int i = 0; i < 3; ++i) prop_loc[(f * P + p) * 3 + i] = float(pp.location[i]);
      const rig::Quat q = pp.rotation.normalized();
      float* o4 = prop_rot.data() + (f * P + p) * 4;
      o4[0] = float(q.w()), o4[1] = float(q.x()), o4[2] = float(q.y()), o4[3] = float(q.z());
    }
  }
  for (float v : rotations)
    if (!std::isfinite(v)) throw Error("bake_poses: the solver produced a non-finite rotation; nothing was keyed");
  py::dict d;
  py::list names;
  for (int b : animated) names.append(r.bones[b].name);
  d["bones"] = names;
  d["rotations"] = to_numpy(std::move(rotations), {F, B, 4});
  py::list prop_names;
  for (const rig::Prop& p : r.props) prop_names.append(p.name);
  d["props"] = prop_names;
  d["prop_locations"] = to_numpy(std::move(prop_loc), {F, P, 3});
  d["prop_rotations"] = to_numpy(std::move(prop_rot), {F, P, 4});
  d["keypoints"] = to_numpy(std::move(stream.keypoints), {static_cast<py::ssize_t>(stream.steps), 50, 2});
  d["audio_seconds"] = stream.seconds();
  // The audio's warnings (silence, channels that cancel in the mix) go both
  // ways: as Python warnings, as load_audio gives them, and in the result,
  // for a host such as the Blender add-on to report.
  py::list warnings;
  auto warn = py::module_::import("warnings").attr("warn");
  for (const std::string& w : stream.warnings) {
    warnings.append(w);
    warn(w);
  }
  d["warnings"] = warnings;
  return d;
}

// The recording's frame grid (motion::frame_count, DESIGN.md "Time") for a
// scene at `fps` (Blender's fps / fps_base).
int64_t frame_count(int64_t samples, int64_t sample_rate, double fps) {
  return motion::frame_count(samples, sample_rate, motion::scene_frame_rate(fps));
}

// Seconds of scene frames counted from the recording's first sample, at the
// exact rate frame_count reads (Blender keeps fps_base 1.001 in float32, so
// fps / fps_base is not quite 30000/1001): the times `a2b bake` samples.
py::array_t<double> frame_seconds(py::array_t<double, py::array::c_style | py::array::forcecast> frames, double fps) {
  const motion::FrameRate rate = motion::scene_frame_rate(fps);
  py::array_t<double> out(frames.size());
  for (py::ssize_t i = 0; i < frames.size(); ++i) out.mutable_data()[i] = rate.time(frames.data()[i]);
  return out;
}

// An --fps option as the exact rational the CLI uses: (num, den).
std::pair<int64_t, int64_t> frame_rate(double fps) {
  const motion::FrameRate r = motion::frame_rate(fps);
  return {r.num, r.den};
}

}  // namespace

void bind_bake(py::module_& m) {
  m.def("frame_count", &frame_count, py::arg("samples"), py::arg("sample_rate"), py::arg("fps"),
        "The number of frames of a recording of `samples` samples at `sample_rate` Hz in a scene at `fps`: the "
        "frames k = 0, 1, … with k / fps < samples / sample_rate, as `a2b bake` counts them (23.976, 29.97 … are "
        "the NTSC rates N·1000/1001). Raises InvalidInput for a rate that is not positive.");
  m.def("frame_seconds", &frame_seconds, py::arg("frames"), py::arg("fps"),
        "Seconds of scene frames counted from the recording's first sample (1-D array of frame offsets, may be "
        "fractional): n · den / num at the exact rate frame_count reads, so 29.97 is 30000/1001 however Blender "
        "rounds fps_base; the times `a2b bake` samples.");
  m.def("frame_rate", &frame_rate, py::arg("fps"),
        "An --fps value (23.976 … 120) as the exact rational (num, den) `a2b bake` uses: 24 → (24, 1), "
        "29.97 → (30000, 1001). Raises InvalidInput outside [23.976, 120].");
  m.def("load_rig", &load_rig_dict, py::arg("path"),
        "A performer rig (rigs/*.json) as a dict: bones (name, parent, head, tail, roll; metres, Blender axes; rest: "
        "the rest orientation in armature space as a quaternion w, x, y, z), "
        "the bones a bake animates, and the props with their attachment and look-at points. Raises InvalidInput.");
  m.def("rig_meshes", &rig_meshes, py::arg("path"),
        "The mannequin and prop meshes of a rig: {object: {material: {positions, normals, joints, indices}}}.");
  m.def("bake_poses", &bake_poses, py::arg("rig"), py::arg("times"), py::arg("audio") = "", py::arg("model") = "",
        py::arg("keypoints") = py::none(), py::arg("smoothing_hz") = 6.0, py::arg("threads") = 1,
        py::arg("progress") = py::none(), py::arg("bow") = py::none(),
        "Poses of the rig at `times` (seconds of the recording): audio + model (or a [T, 50, 2] keypoint stream "
        "at 96 Hz) → features → model → smoothing → IK. A violin's bow: 'sound' plans it from the recording's "
        "onsets, 'keypoints' reads it from the right hand; by default 'sound' with a model, 'keypoints' with a "
        "keypoint stream (as a2b bake --bow). Returns bones, rotations [F, B, 4] (w, x, y, z: each "
        "bone's pose rotation, Blender's rotation_quaternion), props, prop_locations [F, P, 3], prop_rotations "
        "[F, P, 4] (armature space), keypoints, audio_seconds, warnings (also issued as Python warnings: a silent "
        "recording, channels that cancel in the mono mix). Raises InvalidInput.");
}

}  // namespace a2b::python
