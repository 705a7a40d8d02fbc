"""setup.py for `pip install .` (see pyproject.toml): the extension `sera` is
the CMake target sera_python, built by CMake and copied where setuptools
expects it. The version is the CMake project's, so the two cannot differ."""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = pathlib.Path(__file__).resolve().parent


def cmake_version():
    text = (SOURCE / "CMakeLists.txt").read_text(encoding="utf-8")
    match = re.search(r"project\(sera VERSION ([0-9.]+)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no `project(sera VERSION x.y.z ...)`")
    return match.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = pathlib.Path(os.environ.get("SERA_CMAKE_BUILD_DIR") or SOURCE / "build" / "pip")
        if not build_dir.is_absolute():
            build_dir = SOURCE / build_dir
        if not (build_dir / "CMakeCache.txt").exists():
            subprocess.check_call([
                "cmake", "-S", str(SOURCE), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                "-DSERA_BUILD_TESTS=OFF", "-DSERA_BUILD_BENCH=OFF", "-DSERA_BUILD_EXAMPLES=OFF",
                "-DSERA_BUILD_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}"])
        jobs = os.environ.get("SERA_BUILD_JOBS") or str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "sera_python", "-j", jobs])
        built = sorted((build_dir / "python").glob("sera*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one sera*.so in {build_dir / 'python'}, found {built}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


# setuptools' egg-info goes under the ignored build/, not into the source root.
(SOURCE / "build").mkdir(exist_ok=True)

setup(
    version=cmake_version(),
    options={"egg_info": {"egg_base": "build"}},
    packages=[],
    py_modules=[],
    ext_modules=[Extension("sera", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
