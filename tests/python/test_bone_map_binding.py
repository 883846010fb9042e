"""_a2b.BoneMap: the core's rig::BoneMap (tests/native/test_rig.cpp) as the
add-on reaches it. The shipped maps read the same as their JSON; matching
strips the listed prefixes from both sides and takes the rig's first bone
that matches, in the rig's order; a bad map raises InvalidInput naming it."""
import json

import pytest

from a2b_paths import ROOT

MAPS = ROOT / "rigs" / "maps"


@pytest.mark.parametrize("kind", ["mixamo", "rigify"])
def test_shipped_maps_read_as_their_json(a2b_module, kind):
    path = MAPS / f"{kind}.json"
    text = json.loads(path.read_text())
    bone_map = a2b_module.load_bone_map(str(path))
    assert bone_map.bones == text["bones"]
    assert bone_map.prefixes == text["prefixes"]
    assert bone_map.target == text["target"]


def test_matching_strips_prefixes_and_keeps_the_rigs_order(a2b_module):
    mixamo = a2b_module.load_bone_map(str(MAPS / "mixamo.json"))
    assert mixamo.find_target("upper_arm.L", ["mixamorig1:Hips", "mixamorig1:LeftArm"]) == "mixamorig1:LeftArm"
    assert mixamo.find_target("upper_arm.L", ["mixamorig_LeftArm"]) == "mixamorig_LeftArm"
    # Both spellings in one rig: the first in the rig's order wins (the old
    # Python copy preferred the bare name whatever the order).
    assert mixamo.find_target("upper_arm.L", ["mixamorig:LeftArm", "LeftArm"]) == "mixamorig:LeftArm"
    assert mixamo.find_target("upper_arm.L", ["LeftArm", "mixamorig:LeftArm"]) == "LeftArm"
    assert mixamo.find_target("upper_arm.L", ["otherrig:LeftArm"]) == ""  # an unknown prefix is not stripped
    assert mixamo.find_target("spine.005", ["Neck", "Head"]) == ""  # mapped to None
    assert mixamo.source_of("mixamorig1:LeftHandIndex2") == "f_index.02.L"


def test_a_bad_map_names_the_file(a2b_module, tmp_path):
    path = tmp_path / "partial.json"
    path.write_text('{"format": "a2b-bone-map", "target": "x", "bones": {"spine": "Hips"}}')
    with pytest.raises(a2b_module.InvalidInput, match="partial.json: the bone map does not say where bone"):
        a2b_module.load_bone_map(str(path))
    with pytest.raises(a2b_module.InvalidInput, match="nothing.json"):
        a2b_module.load_bone_map(str(tmp_path / "nothing.json"))
    with pytest.raises(a2b_module.InvalidInput, match="text.json: not an a2b bone map"):
        a2b_module.parse_bone_map('{"bones": {}}', "text.json")
