"""setuptools' build_ext for `pip install .`: configures and builds this CMake project (target _vgdr,
which builds vgdr too; Release, no tests or benchmarks) with the installing interpreter, then copies the module
and the vgdr executable (the studies' child runs) into the package. The version is the CMake
project's. VGDR_BUILD_JOBS sets the parallel build jobs (default: all cores)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def cmake_project_version():
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    return re.search(r"project\(vgdr VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    """An extension built by CMake (no sources for setuptools to compile)."""

    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(self.build_temp).resolve() / "cmake"
        jobs = os.environ.get("VGDR_BUILD_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython_EXECUTABLE={sys.executable}", "-DVGDR_PYTHON=ON", "-DVGDR_PYTHON_REQUIRED=ON",
                        "-DVGDR_BUILD_TESTS=OFF", "-DVGDR_BUILD_BENCH=OFF"], check=True)
        # _vgdr depends on vgdr (the studies' child runs): one target builds both in one pass.
        subprocess.run(["cmake", "--build", str(build_dir), "-j", jobs, "--target", "_vgdr"], check=True)
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(build_dir / "python" / "vgdr" / target.name, target)
        (target.parent / "bin").mkdir(exist_ok=True)
        shutil.copy2(build_dir / "vgdr", target.parent / "bin" / "vgdr")


setup(
    version=cmake_project_version(),
    packages=["vgdr"],
    package_dir={"vgdr": "scenarios/python/vgdr"},
    ext_modules=[CMakeExtension("vgdr._vgdr")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-pip"}},  # apart from the CMake build folders (build/, build-test/)
)
