"""Build: besides the ``toolbox`` package, the robot folders and the scenarios ship inside the
package as ``toolbox/_data/{robots,scenarios}`` so that a wheel (a non-editable install) has its
COMAN model and its packaged scenarios (see toolbox/model/data.py)."""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

DATA = ("robots", "scenarios")
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.csv", "*.c3d", "out")


class BuildWithData(build_py):
    def run(self):
        super().run()
        root = Path(__file__).resolve().parent
        target = Path(self.build_lib) / "toolbox" / "_data"
        for name in DATA:
            dst = target / name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(root / name, dst, ignore=IGNORE)


setup(cmdclass={"build_py": BuildWithData})
