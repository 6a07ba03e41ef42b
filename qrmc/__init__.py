"""qrmc: a compiler toolchain for quantum ray marching (Mosier, McGuire, Hachisuka 2023).

Public surface: load a scene, build its walk, compile it to OpenQASM 3.  Everything else is reached
through the submodules named in docs/ and the `qrmc` command.
"""

__version__ = "0.1.0"

from .errors import InputError, QrmcError, RunFailure  # noqa: E402

__all__ = ["__version__", "QrmcError", "InputError", "RunFailure", "load_scene", "build_walk",
           "compile_scene"]


def __getattr__(name):
    # heavy imports (qiskit) only when asked for
    if name == "load_scene":
        from qrmc.compile.scene.loader import load_scene
        return load_scene
    if name == "build_walk":
        from qrmc.compile.walk.walk_model import build_walk
        return build_walk
    if name == "compile_scene":
        from qrmc.compile.compiler import compile_scene
        return compile_scene
    raise AttributeError(name)
