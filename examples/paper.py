"""``taskrec paper`` in Python: reproduce the paper's figures (section III.B and IV) on Talos.

Run: ``python examples/paper.py [OUT_DIR]`` (default ``examples_out/paper``; about 6 s).
"""

import sys
from pathlib import Path

from taskrec.experiments.paper import run_paper

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out") / "paper"
summary = run_paper(out, noise=1e-3, seed=0)  # refuses to overwrite an earlier run's files
print(f"look-alike pair told apart: {summary['look_alike_pair']['told_apart']}")
for figure in summary["figures"]:
    print(f"wrote {out / figure}")
