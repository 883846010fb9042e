// _a2b.BoneMap, _a2b.load_bone_map, _a2b.parse_bone_map, _a2b.propose_bone_map:
// the add-on matches a2b bones to a user's rig through the core's rig::BoneMap
// (the checked and fuzzed one the CLI uses), so both agree on every name.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "python/bindings.h"
#include "rig/bone_map_proposal.h"
#include "rig/rig.h"

namespace a2b::python {
namespace {

// a2b bone → target bone, None where the map says the target has no such bone.
py::dict bones_of(const rig::BoneMap& m) {
  py::dict d;
  for (const auto& [a2b_name, target] : m.to_target) d[py::str(a2b_name)] = target.empty() ? py::object(py::none()) : py::object(py::str(target));
  return d;
}

rig::BoneMap load(const std::string& path) {
  py::gil_scoped_release release;
  return rig::load_bone_map(path);
}

}  // namespace

void bind_rig(py::module_& m) {
  py::class_<rig::BoneMap>(m, "BoneMap", "A bone map (rigs/maps/*.json): a2b bone name → the target rig's bone name.")
      .def_readonly("path", &rig::BoneMap::path)
      .def_readonly("target", &rig::BoneMap::target)
      .def_readonly("prefixes", &rig::BoneMap::prefixes)
      .def_property_readonly("bones", &bones_of, "{a2b bone: target bone, or None where the target has none}")
      .def("find_target", &rig::BoneMap::find_target, py::arg("a2b_name"), py::arg("target_bones"),
           "The bone among target_bones (the rig's own names, prefixed or not) that a2b bone a2b_name drives, "
           "or '' when the map or the rig has none.")
      .def("source_of", &rig::BoneMap::source_of, py::arg("target_name"),
           "The a2b bone that target bone target_name is driven by, or ''.")
      .def("to_json", &rig::bone_map_json, "The map as bone-map JSON text (rigs/README.md), as load_bone_map reads it.");
  m.def("load_bone_map", &load, py::arg("path"),
        "Reads and checks a bone map; raises InvalidInput naming the file and what is wrong.");
  m.def("parse_bone_map", &rig::parse_bone_map, py::arg("text"), py::arg("path"),
        "The same from JSON text; path names it in messages.");
  m.def("propose_bone_map", &rig::propose_bone_map, py::arg("names"), py::arg("parents") = std::vector<std::string>{},
        py::arg("target") = "proposed",
        "A bone map proposed from a rig's bone names (and their parents, '' for a root, when given): Rigify, Mixamo, "
        "the Unreal mannequin, CC/iClone, VRM and the .L/_R/.l/_r, L_/R_, Left/Right side conventions; a2b bones "
        "nothing fits map to None. to_json() writes it for load_bone_map.");
  m.def("mappable_bones", &rig::mappable_bones, "The a2b bones a bone map places (the required ones and the legs).");
}

}  // namespace a2b::python
