"""The documentation's Python API example (docs/how-to/toolchain.md) runs as written, from the repository root."""
import os
import re
import subprocess
import sys

from .conftest import ROOT


def test_the_readme_parameter_study_runs_and_prints_one_line_per_design():
    text = (ROOT / "docs/how-to/toolchain.md").read_text()
    code = re.search(r"<!-- api-example -->\s*```python\n(.*?)```", text, re.S).group(1)
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600,
                       env={**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")})
    assert r.returncode == 0, r.stderr[-2000:]
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("psi = ")]
    assert len(lines) == 4
    o = [float(re.search(r"O = (\d+)", ln).group(1)) for ln in lines]
    assert all(x > 0 for x in o) and o[0] < o[-1]       # a lower pilot ratio damps (section 5)
