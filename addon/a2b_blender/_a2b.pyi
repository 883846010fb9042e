"""Type stub of the compiled core `_a2b` (native/python/): the names, parameters
and results the Blender add-on and the tests call. Held to the built module by
tests/python/test_stub.py: every public name here exists there and the reverse,
with the same parameters, in the same order, with the same defaults."""
from typing import Callable, Optional

import numpy as np
import numpy.typing as npt

__version__: str
PYTHON_VERSION: str


class Error(RuntimeError):
    """Any a2b failure that is not bad input."""


class InvalidInput(ValueError):
    """Bad input (a file, an array, an option): the message names it."""


def load_audio(path: str) -> tuple[npt.NDArray[np.float32], int]:
    """Mono float32 at 44.1 kHz, loudness-normalised: (samples, rate)."""


def mfcc(samples: npt.ArrayLike, rate: float, normalize: bool = True, threads: int = 1) -> npt.NDArray[np.float32]:
    """MFCC-28 at 96 Hz, [T, 28]."""


def feature_options() -> dict:
    """The MFCC parameters, as recorded with features and models."""


def audio_info(path: str) -> dict:
    """format, subtype, sample_rate, channels, frames, seconds."""


def hear_notes(semitone: npt.ArrayLike, templates: npt.ArrayLike, lowest_midi: int = 21, iterations: int = 7,
               analysis_every: int = 2,
               ignored_keys: list[int] = [21, 22, 23, 24, 25, 27, 28, 30, 103, 107, 108]) -> tuple:
    """(activations [T, components], [(start, end, pitch, hand)], the by-hand roll [T, 90]): the piano
    notes the semitone rows hold, by the key templates (features/heard_notes.h); the notes of
    ignored_keys (MIDI) are not heard."""


def load_rig(path: str) -> dict:
    """bones, animated, props (rigs/*.json as plain data)."""


def rig_meshes(path: str) -> dict:
    """{object: {material: {positions, normals, joints, indices}}}."""


def bake_poses(rig: str, times: list[float], audio: str = "", model: str = "",
               keypoints: Optional[npt.ArrayLike] = None, smoothing_hz: float = 6.0, threads: int = 1,
               progress: Optional[Callable[[float], None]] = None, bow: Optional[str] = None) -> dict:
    """bones, rotations [F, B, 4], props, prop_locations [F, P, 3], prop_rotations [F, P, 4], keypoints
    [T, 50, 2], audio_seconds, warnings. bow: 'sound' (a violin's bow planned from the recording's onsets;
    the default with a model) or 'keypoints' (the default with a keypoint stream)."""


def frame_count(samples: int, sample_rate: int, fps: float) -> int:
    """Frames k = 0, 1, … with k / fps < samples / sample_rate (the CLI's count)."""


def frame_seconds(frames: npt.ArrayLike, fps: float) -> npt.NDArray[np.float64]:
    """Seconds of scene frames counted from the recording's first sample, at the exact rate (30000/1001 …)."""


def frame_rate(fps: float) -> tuple[int, int]:
    """An --fps value as the exact (num, den) `a2b bake` uses."""


def lstm_loss_and_grads(weights: dict, x: npt.ArrayLike, target: npt.ArrayLike, mask: npt.ArrayLike,
                        dropout: float = 0.0, seed: int = 0) -> tuple[float, dict]:
    """Masked MSE of LSTM + Linear on a batch and its gradients by PyTorch tensor name."""


class Model:
    """A model file: the LSTM, its normalisation, delay and PCA."""

    def __init__(self, path: str) -> None: ...

    @property
    def path(self) -> str: ...

    @property
    def hidden(self) -> int: ...

    @property
    def bidirectional(self) -> bool: ...

    @property
    def k(self) -> int: ...

    @property
    def delay_steps(self) -> int: ...

    @property
    def metadata(self) -> dict[str, str]: ...

    def forward(self, features: npt.ArrayLike, threads: int = 1, sequential: bool = False,
                warmup: int = 384) -> npt.NDArray[np.float32]:
        """Normalised network outputs [T, k]."""

    def predict(self, features: npt.ArrayLike, threads: int = 1, sequential: bool = False,
                warmup: int = 384) -> npt.NDArray[np.float32]:
        """Keypoints [T, 50, 2], delay applied."""


class BoneMap:
    """A bone map (rigs/maps/*.json): a2b bone name → the target rig's bone name (rig::BoneMap)."""

    @property
    def path(self) -> str: ...

    @property
    def target(self) -> str: ...

    @property
    def prefixes(self) -> list[str]: ...

    @property
    def bones(self) -> dict[str, Optional[str]]: ...

    def find_target(self, a2b_name: str, target_bones: list[str]) -> str:
        """The bone among target_bones that a2b bone a2b_name drives, or ''."""

    def source_of(self, target_name: str) -> str:
        """The a2b bone that target bone target_name is driven by, or ''."""

    def to_json(self) -> str:
        """The map as bone-map JSON text."""


def load_bone_map(path: str) -> BoneMap:
    """Reads and checks a bone map; InvalidInput names the file and what is wrong."""


def parse_bone_map(text: str, path: str) -> BoneMap:
    """The same from JSON text; path names it in messages."""


def propose_bone_map(names: list[str], parents: list[str] = [], target: str = "proposed") -> BoneMap:
    """A bone map proposed from a rig's bone names (and parents, '' for a root)."""


def mappable_bones() -> list[str]:
    """The a2b bones a bone map places."""


def reduce_keys(values: npt.ArrayLike, kind: str = "rotation", tolerance_degrees: float = 0.5,
                tolerance_distance: float = 1e-4, bezier: bool = True, step: int = 1,
                drop_constant: bool = True) -> dict:
    """Key reduction of a channel group [frames, components]: {'keys', 'slopes', 'constant', 'max_deviation'}."""
