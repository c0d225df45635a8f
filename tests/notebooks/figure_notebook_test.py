#!/usr/bin/python3
"""Executes the table-plane figure notebook on a tiny run of its experiment and checks the figure.

Usage: /usr/bin/python3 tests/notebooks/figure_notebook_test.py <source_dir> <path-to-tactex-binary>

1. `tactex experiment table_plane --small` (six trials) into a temporary folder;
2. scripts/run-notebook on notebooks_docs/figures/table_plane.ipynb;
3. the PNG exists, is a figure of the expected size and is not blank (its pixels vary);
4. the notebook fails loudly on a folder without results.
Needs Debian's python3-nbclient, python3-ipykernel and python3-matplotlib (hence /usr/bin/python3).
"""
import os
import subprocess
import sys
import tempfile

import matplotlib.image


def main(argv):
    source, tactex = os.path.abspath(argv[1]), argv[2]
    notebook = os.path.join(source, "notebooks_docs", "figures", "table_plane.ipynb")
    runner = os.path.join(source, "scripts", "run-notebook")
    with tempfile.TemporaryDirectory(prefix="tactex-notebook-") as tmp:
        exp = os.path.join(tmp, "table_plane")
        run = subprocess.run([tactex, "experiment", "table_plane", "--small", "--jobs", "2", "--out", exp],
                             capture_output=True, text=True, timeout=900)
        if run.returncode != 0:
            print("FAIL experiment:", run.stdout[-500:], run.stderr[-500:])
            return 1
        run = subprocess.run(["/usr/bin/python3", runner, notebook, exp], capture_output=True, text=True, timeout=900)
        if run.returncode != 0:
            print("FAIL notebook:", run.stderr[-800:])
            return 1
        png = os.path.join(exp, "figures", "table_plane.png")
        if not os.path.exists(png):
            print("FAIL: no", png)
            return 1
        image = matplotlib.image.imread(png)
        height, width = image.shape[0], image.shape[1]
        spread = float(image[..., :3].std())
        print(f"figure {width}x{height}, pixel std {spread:.3f}; notebook said: {run.stdout.strip()}")
        if width < 400 or height < 200 or spread < 0.01:
            print("FAIL: the figure is too small or blank")
            return 1
        bad = subprocess.run(["/usr/bin/python3", runner, notebook, os.path.join(tmp, "nothing")],
                             capture_output=True, text=True, timeout=300)
        if bad.returncode == 0 or "no results.csv" not in bad.stderr:
            print("FAIL: the notebook did not fail loudly on a folder without results:", bad.stderr[-300:])
            return 1
    print("figure notebook: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
