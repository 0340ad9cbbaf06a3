"""``taskrec imitate`` in Python: execute a human clip's recognized hand movements on Talos.

Needs the mocap extra (``pip install 'taskrec[mocap]'``).

Run: ``python examples/imitate.py [OUT_DIR]`` (default ``examples_out``).
"""

import sys
from pathlib import Path

from taskrec.human import format_imitation_summary, imitate_clip

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
out.mkdir(exist_ok=True)
summary = imitate_clip(
    "humanoid3d_punch", "talos", out / "punch_talos.npz", out / "punch_talos.png", overwrite=True
)
for line in format_imitation_summary(summary):
    print(line)
