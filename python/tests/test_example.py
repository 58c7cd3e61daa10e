"""docs/plan_sortie.py runs (its small sweep) and writes its figure."""
import os
import subprocess
import sys

from conftest import SOURCE_DIR


def test_plan_sortie_quick(tmp_path):
    png = tmp_path / "plan.png"
    p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "docs", "plan_sortie.py"), "--quick", "--out",
                        str(png)], capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 0, p.stderr
    assert "std(R1.pitch)" in p.stdout
    assert png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
