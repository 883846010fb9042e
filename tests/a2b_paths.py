"""Where the tests find the build under test: build/ by default, or $A2B_BUILD."""
import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
ADDON_STAGE = BUILD / "addon" / "a2b_blender"
CLI = BUILD / "a2b"
ARTIFACTS = ROOT / "tests" / "artifacts"
