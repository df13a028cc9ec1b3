"""Rewrites the table of docs/scene-keys.md from the key table of the code (src/scene/keys.cpp).

Usage: update_scene_keys.py TIDESPH [DOC]   (DOC: docs/scene-keys.md by default)
The table is what `TIDESPH --print-keys` prints; it replaces the lines between the markers
<!-- keys: begin --> and <!-- keys: end -->. The unit test SceneKeys.DocumentationIsTheTable
fails until this has been run after a change to the key table.
"""
import argparse
import os
import subprocess
import sys

DOC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "scene-keys.md")
BEGIN, END = "<!-- keys: begin -->", "<!-- keys: end -->"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tidesph")
    parser.add_argument("doc", nargs="?", default=DOC)
    args = parser.parse_args()
    table = subprocess.run([args.tidesph, "--print-keys"], check=True, capture_output=True, text=True).stdout
    with open(args.doc) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        print("update_scene_keys.py: %s has no %s ... %s markers" % (args.doc, BEGIN, END), file=sys.stderr)
        return 2
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    with open(args.doc, "w") as f:
        f.write(head + BEGIN + "\n" + table + END + tail)
    return 0


if __name__ == "__main__":
    sys.exit(main())
