"""A non-editable install carries every subpackage and the report templates (tests run from the
checkout, so without this a missing package only shows on a user's machine)."""
import shutil
import subprocess
import sys
import zipfile

from .conftest import ROOT


def test_wheel_holds_every_package_and_the_templates(tmp_path):
    # a clean copy: setuptools would otherwise reuse an old build/ and hide a missing package
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns("build", "*.egg-info", ".venv", "out", ".git",
                                                             "__pycache__", ".pytest_cache", ".hypothesis"))
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(src)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    names = set(zipfile.ZipFile(next(tmp_path.glob("hydro-*.whl"))).namelist())
    for pkg in [p for top in ("hydrolib", "cli", "reports") for p in (ROOT / top).rglob("__init__.py")]:
        assert pkg.relative_to(ROOT).as_posix() in names, pkg
    for f in ("reports/templates/report.html.j2", "reports/templates/report.css", "hydrolib/solve/rodas.py",
              "hydrolib/solve/rodas.c"):
        assert f in names, f
