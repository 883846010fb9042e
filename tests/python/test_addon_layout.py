"""The add-on's layout rules (issue 14, "the add-on on the core"): scene/
never imports panels/, the add-on's folder is computed in one place
(core/paths.py), and the bone-map matching is the core's, reached through
_a2b, with no Python copy of it in the add-on."""
import ast

from a2b_paths import ROOT

ADDON = ROOT / "addon" / "a2b_blender"


def imports(path):
    """Every module name `path` imports; relative ones keep their dots ('..panels')."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = "." * node.level + (node.module or "")
            names += [base] + [base.rstrip(".") + "." + alias.name for alias in node.names]
    return names


def test_scene_never_imports_panels():
    for path in sorted((ADDON / "scene").glob("*.py")):
        offending = [name for name in imports(path) if "panels" in name.split(".")]
        assert not offending, f"{path.relative_to(ROOT)} imports {offending}"


def test_the_addon_folder_is_computed_in_core_paths_only():
    # headless.py is the exception by necessity: it runs as a script and must
    # find the folder before the package can be imported.
    allowed = {ADDON / "core" / "paths.py", ADDON / "headless.py"}
    for path in sorted(ADDON.rglob("*.py")):
        if path not in allowed:
            assert "__file__" not in path.read_text(), f"{path.relative_to(ROOT)} computes a path from __file__"


def test_no_bone_map_matching_in_python():
    """No module of the add-on reads a bone map's JSON or its prefixes itself:
    tests/blender/test_bone_maps.py shows that what it matches is the core's."""
    for path in sorted(ADDON.rglob("*.py")):
        text = path.read_text()
        assert '"prefixes"' not in text and 'bone_map["bones"]' not in text, f"{path.relative_to(ROOT)} reads bone maps"
