"""The ``neurogen`` command (and ``python -m neurogen``): the program itself, compiled into the
package, so ``pip install ./python`` puts the same ``neurogen`` on the PATH as ``cargo install``."""

import sys

from . import run_program


def main() -> None:
    sys.exit(run_program(["neurogen", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
