#!/usr/bin/env python3
"""Write kernel.csv and kernel.json of an `aggflow kernel` campaign directory (docs/breakage-kernel.md).

    python3 tools/breakage_kernel.py OUT_DIR [--markdown]

`aggflow kernel` runs this at the end of a campaign; run it by hand on a campaign directory that
was stopped part way to get the kernel of the runs finished so far. --markdown also prints the
kernel as Markdown tables.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from breakage import kernel  # noqa: E402

if __name__ == "__main__":
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] != "--markdown"):
        sys.exit(__doc__)
    if not os.path.isfile(os.path.join(sys.argv[1], "campaign.json")):
        sys.exit(f"breakage_kernel.py: {sys.argv[1]}: no campaign.json there (not an `aggflow kernel` output "
                 f"directory)\n{__doc__}")
    k = kernel.write(sys.argv[1])
    if len(sys.argv) == 3:
        print(kernel.markdown(json.loads(open(os.path.join(sys.argv[1], "kernel.json")).read())))
    print(f"breakage_kernel: {len(k['groups'])} (N, G) points, {k['runs_finished']} runs -> "
          f"{os.path.join(sys.argv[1], 'kernel.csv')}, kernel.json")
