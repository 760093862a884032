"""``genlfd reproduce MODEL (--image IMG | --frame NAME=x,y,angle ...) [-o PATH.csv]``: a path for a new scene.

Finds the model's frames (localised in the image, hidden leads inferred from their group; or given
by name), regresses the path by TP-GMR and writes ``t,x,y,z,g[,yaw]`` CSV atomically (or prints it).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from genlfd._arguments import description, output_file


def register(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="reproduce the task's path in a new scene",
                              description=description(__doc__))
    p.add_argument("model", type=Path, help="task model file written by 'genlfd train'")
    p.add_argument("--image", type=Path, help="image of the new scene (image-frame models)")
    p.add_argument("--depth", type=Path, help="optional depth image (.npy, metres along the optical axis)")
    p.add_argument("--frame", action="append", default=[], metavar="NAME=x,y,angle",
                   help="a known frame's pose (metres, metres, radians); repeat for every frame")
    p.add_argument("-o", "--output", type=output_file, help="CSV file to write (default or '-': print to stdout)")
    p.set_defaults(func=main)


def parse_frame(text: str):
    from genlfd.errors import InvalidInput

    name, sep, rest = text.partition("=")
    parts = rest.split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if not sep or not name.strip() or len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise InvalidInput(f"--frame {text!r}: expected NAME=x,y,angle with three finite numbers (metres, metres, "
                           "radians), e.g. --frame cube=0.45,-0.25,0.3")
    return name.strip(), tuple(values)


def path_csv(path) -> str:
    """CSV of a reproduced path: t,x,y,z,g, and yaw (radians) when the model learnt it."""
    header = "t,x,y,z,g" + (",yaw" if len(path) and len(path[0]) == 6 else "")
    lines = [header] + [",".join(repr(float(v)) for v in row) for row in path]
    return "\n".join(lines) + "\n"


def main(args: argparse.Namespace) -> int:
    from genlfd.errors import InvalidInput
    from genlfd.pipeline import reproduce
    from genlfd._atomic import atomic_write
    from genlfd.task_model import TaskModel

    if (args.image is None) == (not args.frame):
        raise InvalidInput("give either --image IMG (image frames) or --frame NAME=x,y,angle ... (known frames)")
    if args.depth is not None and args.image is None:
        raise InvalidInput("--depth goes with --image (the depth of that image); known frames (--frame) read no "
                           "image or depth")
    known = None
    if args.frame:
        known = {}
        for text in args.frame:
            name, pose = parse_frame(text)
            if name in known:
                raise InvalidInput(f"--frame {name} given twice")
            known[name] = pose
    model = TaskModel.load(args.model)
    image = depth = None
    if args.image is not None:
        from genlfd import _genlfd

        # Decoded by the core, as a C++ controller decodes it (one decoder: the same pixels).
        image = _genlfd.vision.read_image(str(args.image))
        if args.depth is not None:
            depth = _genlfd.vision.read_depth(str(args.depth))
    if model.source == "known" and image is not None:
        raise InvalidInput(f"{args.model} uses known frames {model.frame_names}: give them with --frame NAME=x,y,angle")
    if model.source == "image" and known is not None:
        raise InvalidInput(f"{args.model} finds its frames in the image: give --image IMG")
    path, found = reproduce(model, image=image, depth=depth, known=known)
    text = path_csv(path)
    frames = ", ".join(f"{n} ({x:.3f}, {y:.3f}, {a:.2f} rad{'' if s else ', inferred'})"
                       for n, (x, y, a), s in zip(found.names, found.poses, found.seen))
    if args.output is None or str(args.output) == "-":  # "-o -" is stdout, as for most tools
        sys.stdout.write(text)
        print(f"frames: {frames}", file=sys.stderr)
    else:
        if args.output.parent and not args.output.parent.exists():
            raise InvalidInput(f"cannot write {args.output}: folder {args.output.parent} does not exist")
        atomic_write(args.output, text.encode())
        print(f"frames: {frames}")
        print(f"wrote {len(path)} points to {args.output}")
    return 0
