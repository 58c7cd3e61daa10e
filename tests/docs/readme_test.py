#!/usr/bin/env python3
"""The README's commands, run as a user would run them (ctest: readme_commands).

Every ```sh / ```bash / ```python block of README.md must be preceded by a
marker line:
    <!-- runnable -->                 the block is run by this test
    <!-- not runnable: REASON -->     it is not (a long study, an install)
An unmarked block is an error, so a new command cannot slip past the test.
The runnable blocks run in README order, in one fresh folder that holds
links to the checkout's problems/, data/ and docs/, with `radreg` on PATH
being the binary under test; a shell block runs under `set -euo pipefail`,
so any command that exits non-zero fails the test, naming the block's line.

usage: readme_test.py README RADREG_BINARY [PYTHON PYTHONPATH]
       readme_test.py --self-test
"""
import os
import re
import subprocess
import sys
import tempfile

MARK_RUN = re.compile(r"^<!-- runnable -->\s*$")
MARK_SKIP = re.compile(r"^<!-- not runnable: (.+) -->\s*$")
FENCE = re.compile(r"^```(\w*)\s*$")
CHECKED = {"sh", "bash", "python"}


def blocks(text, name="README.md"):
    """[(line, language, runnable, code)]; raises ValueError on an unmarked block."""
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        lang = m.group(1)
        start = i
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        if j == len(lines):
            raise ValueError(f"{name}:{start + 1}: code block not closed")
        if lang in CHECKED:
            prev = lines[start - 1] if start > 0 else ""
            if MARK_RUN.match(prev):
                runnable = True
            elif MARK_SKIP.match(prev):
                runnable = False
            else:
                raise ValueError(
                    f"{name}:{start + 1}: ```{lang} block without a marker line before it "
                    "(<!-- runnable --> or <!-- not runnable: REASON -->)")
            out.append((start + 1, lang, runnable, "\n".join(lines[start + 1:j])))
        i = j + 1
    return out


def run(readme, radreg, python=None, pythonpath=None):
    text = open(readme, encoding="utf-8").read()
    found = blocks(text, os.path.basename(readme))
    source = os.path.dirname(os.path.abspath(readme))
    ran = skipped = 0
    with tempfile.TemporaryDirectory(prefix="radreg_readme_") as work:
        bindir = os.path.join(work, ".bin")
        os.mkdir(bindir)
        os.symlink(os.path.abspath(radreg), os.path.join(bindir, "radreg"))
        for d in ("problems", "data", "docs"):
            os.symlink(os.path.join(source, d), os.path.join(work, d))
        env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""),
                   GLOG_minloglevel="2", MPLBACKEND="Agg")
        for line, lang, runnable, code in found:
            if not runnable:
                skipped += 1
                continue
            if lang == "python":
                if not python:
                    print(f"README.md:{line}: python block not run (no Python module built)")
                    skipped += 1
                    continue
                env_py = dict(env, PYTHONPATH=os.path.abspath(pythonpath) if pythonpath else "")
                cmd = [python, "-c", code]
                proc = subprocess.run(cmd, cwd=work, env=env_py, capture_output=True, text=True)
            else:
                proc = subprocess.run(["bash", "-c", "set -euo pipefail\n" + code], cwd=work,
                                      env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                print(f"README.md:{line}: the {lang} block failed (exit {proc.returncode}):\n{code}\n"
                      f"--- stdout ---\n{proc.stdout[-4000:]}\n--- stderr ---\n{proc.stderr[-4000:]}")
                return 1
            ran += 1
    print(f"README: {ran} blocks run, {skipped} marked not runnable")
    return 0 if ran > 0 else 1


def self_test():
    ok = blocks("<!-- runnable -->\n```sh\necho a\n```\n<!-- not runnable: long -->\n```bash\nx\n```\n```\nplain\n```\n")
    assert [(b[0], b[1], b[2]) for b in ok] == [(2, "sh", True), (6, "bash", False)], ok
    for bad, msg in (("text\n```sh\necho\n```\n", "README.md:2: ```sh block without a marker line"),
                     ("<!-- runnable -->\n```sh\necho\n", "README.md:2: code block not closed")):
        try:
            blocks(bad)
        except ValueError as e:
            assert str(e).startswith(msg), str(e)
        else:
            raise AssertionError("accepted: " + bad)
    print("self-test passed")
    return 0


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(self_test())
    if len(sys.argv) not in (3, 5):
        sys.exit(__doc__)
    try:
        sys.exit(run(*sys.argv[1:]))
    except ValueError as e:
        print(e)
        sys.exit(1)
