"""AllanTools' estimators on the phase records benches/family-wasm.mjs writes (target/bench/family-*.f64), each at
octave τ, for the side-by-side timings of `make bench`. An estimator whose first call exceeds the budget is timed
once. Prints one JSON line. Usage: python3 allantools_family.py [dir]
"""
import json
import sys
import time
from pathlib import Path

import allantools
import numpy as np

FAMILY = [
    ("adev", 100_000), ("oadev", 100_000), ("mdev", 100_000), ("tdev", 100_000), ("hdev", 100_000),
    ("ohdev", 100_000), ("totdev", 100_000), ("tierms", 100_000), ("mtie", 100_000),
    ("mtotdev", 10_000), ("ttotdev", 10_000), ("htotdev", 10_000), ("theo1", 10_000),
]
BUDGET_S = 120.0

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "target/bench")
results = []
for name, points in FAMILY:
    x = np.fromfile(out_dir / f"family-{points}.f64", dtype="<f8")
    function = getattr(allantools, name)
    best = float("inf")
    for _ in range(2):
        started = time.perf_counter()
        try:
            function(x, rate=1.0, data_type="phase", taus="octave")
        except MemoryError:
            best = float("nan")
            break
        best = min(best, time.perf_counter() - started)
        if best > BUDGET_S / 4:
            break
    results.append({"estimator": name, "points": points, "seconds": best})
    print(f"allantools {name} ({points} points): {best:.3f} s", file=sys.stderr)
print(json.dumps({"family": results, "allantools": allantools.__version__}))
