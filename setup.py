"""pip install --no-build-isolation .  (docs/python.md): builds the module
with the project's CMake build (into build-pip/, or $GRASPMAP_PIP_BUILD_DIR)
for the interpreter that runs pip, and packs it with the plugins it loads."""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.abspath(os.environ.get("GRASPMAP_PIP_BUILD_DIR", os.path.join(ROOT, "build-pip")))
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                               f"-DPython3_EXECUTABLE={sys.executable}", "-DGRASPMAP_BUILD_TESTS=OFF",
                               "-DGRASPMAP_BUILD_BENCH=OFF"])
        subprocess.check_call(["cmake", "--build", build, "--target", "graspmap_python", "--parallel",
                               str(os.cpu_count() or 1)])
        built = glob.glob(os.path.join(build, "python", "graspmap", "_graspmap*.so"))
        if not built:
            sys.exit("graspmap: the CMake build made no Python module; see its 'graspmap: ... Python' line")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copy2(built[0], target)
        plugins = os.path.join(os.path.dirname(target), "plugins")
        os.makedirs(plugins, exist_ok=True)
        for so in glob.glob(os.path.join(build, "lib", "graspmap", "plugins", "*.so")):
            shutil.copy2(so, plugins)
            os.chmod(os.path.join(plugins, os.path.basename(so)), 0o755)


setup(
    name="graspmap",
    version="0.1.0",
    description="Global graspability maps: numpy in, numpy out",
    packages=["graspmap"],
    package_dir={"": "python"},
    package_data={"graspmap": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("graspmap._graspmap", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.8",
    install_requires=["numpy"],
    zip_safe=False,
)
