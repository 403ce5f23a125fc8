#!/usr/bin/env python3
"""Writes a world mirrored about the arena's middle line (x or y): the same room and route with
every turn the other way round, a world the tuning has not seen (docs/experiments.md).

Usage: scripts/mirror_world.py IN.json x|y OUT.json
"""
import copy
import json
import sys


def mirror(world, axis):
    w = copy.deepcopy(world)
    k = 0 if axis == "x" else 1
    lo, hi = w["arena"]["min"][k], w["arena"]["max"][k]

    def flip(p):
        q = list(p)
        q[k] = lo + hi - q[k]
        return q

    for o in w["objects"]:
        o["position"] = flip(o["position"])
        o["yaw_deg"] = ((180 - o["yaw_deg"]) if axis == "x" else -o["yaw_deg"]) % 360
    for wall in w["walls"]:
        wall["from"], wall["to"] = flip(wall["from"]), flip(wall["to"])
    w["teach"]["path"] = [flip(p) for p in w["teach"]["path"]]
    w["name"] = f"{w['name']}-mirror-{axis}"
    return w


def main():
    if len(sys.argv) != 4 or sys.argv[2] not in ("x", "y"):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        world = json.load(f)
    with open(sys.argv[3], "w") as f:
        json.dump(mirror(world, sys.argv[2]), f, indent=1)


if __name__ == "__main__":
    main()
