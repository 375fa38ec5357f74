#!/usr/bin/env python3
"""Write kernel.csv and kernel.json of an `aggflow kernel` campaign directory (docs/breakage-kernel.md).

    python3 tools/breakage_kernel.py OUT_DIR [--markdown] [--figures DIR]

`aggflow kernel` runs this at the end of a campaign; run it by hand on a campaign directory that
was stopped part way to get the kernel of the runs finished so far. --markdown also prints the
kernel as Markdown tables; --figures writes DIR/survival.png (Kaplan-Meier curves per (N, G)) and
DIR/rate.png (the rate against G per N, with both fits).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from breakage import figures as breakage_figures  # noqa: E402
from breakage import kernel  # noqa: E402

if __name__ == "__main__":
    args, markdown, figures = sys.argv[1:], False, None
    if "--markdown" in args:
        args.remove("--markdown")
        markdown = True
    if "--figures" in args:
        i = args.index("--figures")
        if i + 1 >= len(args):
            sys.exit(__doc__)
        figures = args.pop(i + 1)
        args.pop(i)
    if len(args) != 1:
        sys.exit(__doc__)
    out = args[0]
    if not os.path.isfile(os.path.join(out, "campaign.json")):
        sys.exit(f"breakage_kernel.py: {out}: no campaign.json there (not an `aggflow kernel` output "
                 f"directory)\n{__doc__}")
    k = kernel.write(out)
    written = json.loads(open(os.path.join(out, "kernel.json")).read())
    if markdown:
        print(kernel.markdown(written))
    if figures:
        os.makedirs(figures, exist_ok=True)
        print("breakage_kernel: " + ", ".join(breakage_figures.write(written, figures)))
    print(f"breakage_kernel: {len(k['groups'])} (N, G) points, {k['runs_finished']} runs -> "
          f"{os.path.join(out, 'kernel.csv')}, kernel.json")
