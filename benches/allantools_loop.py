"""What a user does today without a DAVAR tool: AllanTools' oadev called on each window in a Python loop.

Runs the speed cases of benches/speed.rs on the same records (target/bench/*.f64) and prints one JSON line. Long
cases are timed on their first windows (at least 20 s or all of them) and scaled to the whole run, since every
window costs the same. Window 0's deviation is checked against ours. Usage: python3 allantools_loop.py [dir]
"""
import json
import sys
import time
from pathlib import Path

import allantools
import numpy as np

BUDGET_S = 20.0

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "target/bench")
native = json.loads((out_dir / "native.json").read_text())
results = []
for case in native["cases"]:
    rate = np.fromfile(out_dir / case["file"], dtype="<f8")
    window, step, tau0 = case["window"], case["step"], case["tau0"]
    taus = np.array(case["m"], dtype=float) * tau0
    windows = (len(rate) - window) // step + 1
    started = time.perf_counter()
    done = 0
    while done < windows and (done < 3 or time.perf_counter() - started < BUDGET_S):
        s = done * step
        _, adev, _, _ = allantools.oadev(rate[s : s + window], rate=1 / tau0, data_type="freq", taus=taus)
        if done == 0:
            ours = np.array(case["firstWindowAdev"])
            difference = float(np.max(np.abs(adev / ours - 1)))
        done += 1
    elapsed = time.perf_counter() - started
    results.append(
        {
            "name": case["name"],
            "windowsTimed": done,
            "windows": windows,
            "seconds": elapsed * windows / done,
            "firstWindowMaxRelativeDifference": difference,
        }
    )
print(json.dumps({"allantools": allantools.__version__, "numpy": np.__version__, "cases": results}))
