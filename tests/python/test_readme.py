"""The README's Python example runs as written and prints what it says."""
import os
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_example():
    text = README.read_text()
    section = text[text.index("## From Python"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_example_runs(tmp_path):
    script = tmp_path / "example.py"
    script.write_text(readme_example())
    env = dict(os.environ, MPLBACKEND="Agg")  # plt.show() draws off-screen
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert re.search(r"^ok: \d+ of \d+ stars matched$", out, re.M), out
    error = re.search(r"attitude error \(x, y, roll\): \[(.*)\] arcsec; sigma: \[(.*)\]", out)
    errors, sigmas = (list(map(float, g.split())) for g in error.groups())
    assert all(abs(e) < 4 * s for e, s in zip(errors, sigmas)), out
    assert len(re.findall(r"^refraction star \d+: R = ", out, re.M)) >= 3, out
