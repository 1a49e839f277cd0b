#!/usr/bin/python3
"""The plotting scripts under an interpreter without matplotlib (another python3 first on PATH)
name what is missing and the interpreter to use, and exit non-zero, instead of a traceback."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
failures = 0
for script in ("tools/plot.py", "tools/lambda_study.py", "tools/precision_study.py", "tools/compare.py",
               "tools/defaults_study.py"):
    # matplotlib made unimportable, as in an interpreter that does not have it
    code = ("import sys, runpy; sys.modules['matplotlib'] = None; sys.argv = [sys.argv[1], '--help']; "
            "runpy.run_path(sys.argv[0], run_name='__main__')")
    r = subprocess.run([sys.executable, "-c", code, os.path.join(ROOT, script)], capture_output=True, text=True)
    ok = r.returncode != 0 and "matplotlib is missing" in r.stderr and "/usr/bin/python3" in r.stderr \
        and "Traceback" not in r.stderr
    print(f"{script}: {'ok' if ok else 'FAILED'} (exit {r.returncode}): {r.stderr.strip()[:200]}")
    failures += not ok
    # and with matplotlib, --help works
    r = subprocess.run([sys.executable, os.path.join(ROOT, script), "--help"], capture_output=True, text=True)
    print(f"{script} --help: exit {r.returncode}")
    failures += r.returncode != 0
sys.exit(1 if failures else 0)
