"""The add-on as users get it: one version everywhere, and the zip installs
into a fresh user folder and enables — as a legacy add-on in Blender 3.4, as
an extension in 4.5 and 5.0 — and survives register → unregister → register."""
import ast
import subprocess
import tomllib

import pytest

from a2b_paths import BUILD, CLI, ROOT


def addon_zip():
    zips = sorted(BUILD.glob("a2b_blender-*-linux-x64-py311.zip"))
    assert zips, f"no add-on zip in {BUILD}: build first"
    return zips[-1]


def test_one_version_everywhere(a2b_module):
    init = (ROOT / "addon" / "a2b_blender" / "__init__.py").read_text()
    bl_info = ast.literal_eval(init.split("bl_info = ", 1)[1].split("\n}\n", 1)[0] + "\n}")
    manifest = tomllib.loads((ROOT / "addon" / "a2b_blender" / "blender_manifest.toml").read_text())
    cli = subprocess.run([str(CLI), "--version"], capture_output=True, text=True).stdout.split()[1]
    version = a2b_module.__version__
    assert ".".join(map(str, bl_info["version"])) == version
    assert manifest["version"] == version
    assert cli == version
    assert addon_zip().name == f"a2b_blender-{version}-linux-x64-py311.zip"


def test_zip_installs_enables_and_reregisters(blender, tmp_path, monkeypatch):
    user = tmp_path / "user"
    monkeypatch.setenv("BLENDER_USER_RESOURCES", str(user))
    monkeypatch.setenv("BLENDER_USER_SCRIPTS", str(user / "scripts"))
    monkeypatch.setenv("BLENDER_USER_EXTENSIONS", str(user / "extensions"))
    legacy = blender.name == "blender-3.4"
    info = blender(f"""
        import addon_utils
        sys.path.remove({str(BUILD / "addon")!r})  # only the installed copy may be found
        zip_path = {str(addon_zip())!r}
        if {legacy!r}:
            bpy.ops.preferences.addon_install(filepath=zip_path)
            name = "a2b_blender"
            bpy.ops.preferences.addon_enable(module=name)
        else:
            bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
            name = "bl_ext.user_default.a2b_blender"
        states = [name in bpy.context.preferences.addons]
        module = sys.modules[name]
        bpy.ops.preferences.addon_disable(module=name)
        states.append(name in bpy.context.preferences.addons)
        bpy.ops.preferences.addon_enable(module=name)
        states.append(name in bpy.context.preferences.addons)
        result({{"states": states, "file": sys.modules[name].__file__, "problem": module.core.native.problem()}})
    """)
    assert info["states"] == [True, False, True]
    assert info["file"].startswith(str(user))
    assert info["problem"] is None
