"""Reproduce the case study of the seed paper (Figs. 3 to 6) and check its statements.

Usage::

    python examples/paper_case_study.py --out paper-figures

writes ``fig3.png`` ... ``fig6.png`` into the folder and prints, for each
numerical statement of Lessanibahri et al. (CableCon 2017), the value computed
by polycdpr and whether it holds.  The same as ``polycdpr paper --out DIR``.
Exit status 0 when every statement holds, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys

from polycdpr.paper import format_table, reproduce


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="paper-figures", help="folder for the PNG files")
    parser.add_argument("--grid", type=int, nargs=2, default=(150, 110), metavar=("NX", "NY"),
                        help="cells of the workspace grid of Figs. 4 and 6")
    args = parser.parse_args(argv)
    results = reproduce(args.out, grid=tuple(args.grid))
    print(format_table(results))
    return 0 if all(r.holds for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
