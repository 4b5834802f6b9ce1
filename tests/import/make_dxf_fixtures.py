#!/usr/bin/python3
"""Writes the DXF fixtures of tests/import and tests/proto/cli_test with ezdxf (Debian's
python3-ezdxf), a DXF writer independent of the dxflib reader tolgrasp imports with, so the
tests check tolgrasp against drawings as a CAD program writes them.

Usage: make_dxf_fixtures.py OUTDIR      (writes OUTDIR/*.dxf; run by the tests at test time)

Every fixture's exact geometry is stated here and checked on paper in the tests.
"""
import math
import os
import sys

import ezdxf
from ezdxf.math import OCS


def new(units=4):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = units  # 4 = mm, 0 = unitless
    return doc, doc.modelspace()


def save(doc, out, name):
    doc.saveas(os.path.join(out, name))


def main(out):
    os.makedirs(out, exist_ok=True)

    # 100 x 40 mm rectangle, one closed LWPOLYLINE.
    doc, msp = new()
    msp.add_lwpolyline([(0, 0), (100, 0), (100, 40), (0, 40)], close=True)
    save(doc, out, "rectangle.dxf")

    # The 80 x 60 x 12 L-bracket of examples/parts/l_bracket.json as six LINEs in shuffled
    # order and mixed directions, with end gaps of 1e-7 mm (below the join tolerance).
    doc, msp = new()
    p = [(0, 0), (80, 0), (80, 12), (12, 12), (12, 60), (0, 60)]
    edges = [(p[i], p[(i + 1) % 6]) for i in range(6)]
    for k, (a, b) in enumerate([edges[3], edges[0], edges[5], edges[1], edges[4], edges[2]]):
        if k % 2 == 1:
            a, b = b, a
        msp.add_line((a[0] + 1e-7, a[1]), b)
    save(doc, out, "l_bracket_lines.dxf")

    # 80 x 50 plate with its top-right corner rounded, r = 10, by a bulge of tan(90 deg / 4)
    # on the LWPOLYLINE vertex (80, 40): exact area 80 * 50 - (1 - pi / 4) * 10^2.
    doc, msp = new()
    bulge = math.tan(math.radians(90) / 4)
    msp.add_lwpolyline([(0, 0, 0), (80, 0, 0), (80, 40, bulge), (70, 50, 0), (0, 50, 0)],
                       format="xyb", close=True)
    save(doc, out, "rounded_plate.dxf")

    # 60 x 40 plate on layer CUT with two holes: a CIRCLE r = 8 at (20, 20) and a slot
    # (two ARCs r = 4 and two LINEs, centres (38, 20) and (48, 20)); a TEXT and a dimension
    # line on layer NOTES.
    doc, msp = new()
    doc.layers.add("CUT")
    doc.layers.add("NOTES")
    doc.layers.add("EMPTY")
    cut = {"layer": "CUT"}
    msp.add_lwpolyline([(0, 0), (60, 0), (60, 40), (0, 40)], close=True, dxfattribs=cut)
    msp.add_circle((20, 20), 8, dxfattribs=cut)
    msp.add_line((38, 16), (48, 16), dxfattribs=cut)
    msp.add_arc((48, 20), 4, -90, 90, dxfattribs=cut)
    msp.add_line((48, 24), (38, 24), dxfattribs=cut)
    msp.add_arc((38, 20), 4, 90, 270, dxfattribs=cut)
    msp.add_text("PLATE 60x40", dxfattribs={"layer": "NOTES"})
    msp.add_line((0, -10), (60, -10), dxfattribs={"layer": "NOTES"})
    save(doc, out, "plate_with_holes.dxf")

    # A stadium (obround) from ARC and LINE entities: lines y = 0 and y = 20 from x = 0 to 50,
    # half circles r = 10 about (50, 10) and (0, 10). The right arc is written in a mirrored
    # object coordinate system (extrusion (0, 0, -1)), as some CAD programs do.
    # Exact area 50 * 20 + pi * 10^2.
    doc, msp = new()
    msp.add_line((0, 0), (50, 0))
    ocs = OCS((0, 0, -1))
    centre = ocs.from_wcs((50, 10, 0))
    # WCS angles -90..90 counter-clockwise are OCS angles 90..270 (x mirrored).
    msp.add_arc(centre, 10, 90, 270, dxfattribs={"extrusion": (0, 0, -1)})
    msp.add_line((50, 20), (0, 20))
    msp.add_arc((0, 10), 10, 90, 270)
    save(doc, out, "stadium.dxf")

    # A disc: one CIRCLE r = 25 about (5, -3). Exact area pi 25^2.
    doc, msp = new()
    msp.add_circle((5, -3), 25)
    save(doc, out, "disc.dxf")

    # An open chain: three sides of a square (the fourth LINE missing).
    doc, msp = new()
    msp.add_line((0, 0), (30, 0))
    msp.add_line((30, 0), (30, 30))
    msp.add_line((30, 30), (0, 30))
    save(doc, out, "open_chain.dxf")

    # Two disjoint loops: a 40 x 40 and a 20 x 10 rectangle beside it.
    doc, msp = new()
    msp.add_lwpolyline([(0, 0), (40, 0), (40, 40), (0, 40)], close=True)
    msp.add_lwpolyline([(60, 0), (80, 0), (80, 10), (60, 10)], close=True)
    save(doc, out, "two_loops.dxf")

    # A self-intersecting loop (a bow tie).
    doc, msp = new()
    msp.add_lwpolyline([(0, 0), (20, 20), (20, 0), (0, 20)], close=True)
    save(doc, out, "bowtie.dxf")

    # Polylines that repeat their first point at the end: flagged closed as well (a zero-length
    # closing segment), and not flagged closed (closed only by the repeated point).
    doc, msp = new()
    msp.add_lwpolyline([(0, 0), (30, 0), (30, 10), (0, 10), (0, 0)], close=True)
    save(doc, out, "closed_twice.dxf")
    doc, msp = new()
    msp.add_lwpolyline([(0, 0), (30, 0), (30, 10), (0, 10), (0, 0)], close=False)
    save(doc, out, "closed_by_point.dxf")

    # Unitless drawing (the rectangle again, $INSUNITS 0) and one in inches (4 x 2 in).
    doc, msp = new(units=0)
    msp.add_lwpolyline([(0, 0), (100, 0), (100, 40), (0, 40)], close=True)
    save(doc, out, "unitless.dxf")
    doc, msp = new(units=1)
    msp.add_lwpolyline([(0, 0), (4, 0), (4, 2), (0, 2)], close=True)
    save(doc, out, "inches.dxf")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
