"""``python -m vkc_up.kinematics.models [--out DIR]``: regenerate the URDF models."""

from __future__ import annotations

import argparse

from vkc_up.kinematics.models import URDF_DIR, write_models


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vkc_up.kinematics.models", description=__doc__)
    parser.add_argument("--out", default=str(URDF_DIR), help=f"output directory (default {URDF_DIR})")
    args = parser.parse_args(argv)
    for stem, path in write_models(args.out).items():
        print(f"{stem}: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
