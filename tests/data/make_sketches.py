#!/usr/bin/env python3
# Regenerates the SVG sketch fixtures in this folder: front-view scaffold figures drawn the way
# editors write them. Run: python3 make_sketches.py
import math

def rotated_box(cx, cy, length, width, angle_deg, taper=1.0):
    """A limb: a tapered box along direction angle (0 = pointing down), centred at (cx, cy)."""
    a = math.radians(angle_deg)
    ax, ay = math.sin(a), math.cos(a)          # along the limb, pointing down at 0
    rx, ry = ay, -ax                            # across
    h, w0, w1 = length / 2, width / 2, width * taper / 2
    pts = [(-w0, -h), (w0, -h), (w1, h), (-w1, h)]
    return [(cx + x * rx + y * ax, cy + x * ry + y * ay) for x, y in pts]

def ellipse_pts(cx, cy, rx, ry, n=24, angle_deg=0):
    a = math.radians(angle_deg)
    out = []
    for i in range(n):
        t = 2 * math.pi * i / n
        x, y = rx * math.cos(t), ry * math.sin(t)
        out.append((cx + x * math.cos(a) - y * math.sin(a), cy + x * math.sin(a) + y * math.cos(a)))
    return out

def rel_path(pts):
    """An Inkscape-style path: a relative moveto, relative linetos, closed with z."""
    d = "m %.2f,%.2f" % pts[0]
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        d += " %.2f,%.2f" % (x1 - x0, y1 - y0)
    return d + " z"

def curvy_path(pts):
    """Absolute cubic curves through the points (Catmull-Rom), as a pen tool writes them."""
    n = len(pts)
    d = "M %.2f %.2f" % pts[0]
    for i in range(n):
        p0, p1, p2, p3 = pts[i - 1], pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        c1 = (p1[0] + (p2[0] - p0[0]) / 6, p1[1] + (p2[1] - p0[1]) / 6)
        c2 = (p2[0] - (p3[0] - p1[0]) / 6, p2[1] - (p3[1] - p1[1]) / 6)
        d += " C %.2f %.2f %.2f %.2f %.2f %.2f" % (c1 + c2 + p2)
    return d + " Z"

def mirror(pts, axis=100):
    return [(2 * axis - x, y) for x, y in pts]

def figure(pose="standing"):
    """Part outlines of a 200 x 420 figure (SVG user units, y down)."""
    p = {}
    p["head"] = ("ellipse", (100, 42, 22, 28))
    p["neck"] = ("poly", rotated_box(100, 74, 20, 16, 0))
    p["chest"] = ("poly", [(58, 82), (142, 82), (132, 162), (68, 162)])
    p["abdomen"] = ("poly", [(70, 156), (130, 156), (127, 218), (73, 218)])
    p["upper_arm_l"] = ("poly", rotated_box(154, 124, 84, 22, 16, 0.85))
    p["forearm_l"] = ("poly", rotated_box(170, 196, 72, 18, 6, 0.8))
    p["hand_l"] = ("ellipse", (172, 242, 10, 15))
    p["thigh_l"] = ("poly", rotated_box(114, 262, 96, 32, -3, 0.75))
    p["shin_l"] = ("poly", rotated_box(117, 350, 86, 22, -2, 0.8))
    p["foot_l"] = ("ellipse", (124, 400, 19, 8))
    for part in ["upper_arm", "forearm", "hand", "thigh", "shin", "foot"]:
        kind, geo = p[part + "_l"]
        if kind == "poly":
            p[part + "_r"] = ("poly", mirror(geo))
        else:
            cx, cy, rx, ry = geo
            p[part + "_r"] = ("ellipse", (200 - cx, cy, rx, ry))
    if pose == "posed":
        # The left arm raised above the head, the upper body leaning to the character's right.
        p["upper_arm_l"] = ("poly", rotated_box(157, 59, 84, 22, 149, 0.85))
        p["forearm_l"] = ("poly", rotated_box(180, -3, 72, 18, 171, 0.8))
        p["hand_l"] = ("ellipse", (187, -52, 10, 15))
        lean = math.radians(-10)  # about the hips, at (100, 215)
        def turn(pts):
            return [(100 + (x - 100) * math.cos(lean) - (y - 215) * math.sin(lean),
                     215 + (x - 100) * math.sin(lean) + (y - 215) * math.cos(lean)) for x, y in pts]
        for part in ["head", "neck", "chest", "upper_arm_l", "forearm_l", "hand_l", "upper_arm_r", "forearm_r", "hand_r"]:
            kind, geo = p[part]
            pts = geo if kind == "poly" else ellipse_pts(*geo)
            p[part] = ("poly", turn(pts))
    if pose == "heroic":
        # Broad shoulders, a narrow waist, long legs, a small head.
        p["head"] = ("ellipse", (100, 46, 17, 22))
        p["chest"] = ("poly", [(40, 80), (160, 80), (135, 168), (65, 168)])
        p["abdomen"] = ("poly", [(72, 162), (128, 162), (124, 222), (76, 222)])
        for part in ["upper_arm", "forearm"]:
            kind, geo = p[part + "_l"]
            cx = sum(x for x, _ in geo) / 4 + 10
            p[part + "_l"] = ("poly", [(x + 10 + (x - cx) * 0.4, y) for x, y in geo])
            p[part + "_r"] = ("poly", mirror(p[part + "_l"][1]))
    if pose == "cartoon":
        # A small head on huge limbs and a small torso (the thesis's V2).
        p["head"] = ("ellipse", (100, 52, 14, 17))
        p["chest"] = ("poly", [(74, 82), (126, 82), (120, 150), (80, 150)])
        p["abdomen"] = ("poly", [(80, 146), (120, 146), (118, 200), (82, 200)])
        p["upper_arm_l"] = ("poly", rotated_box(148, 122, 84, 40, 16, 0.9))
        p["forearm_l"] = ("poly", rotated_box(164, 196, 72, 36, 6, 0.9))
        p["hand_l"] = ("ellipse", (168, 246, 18, 20))
        p["thigh_l"] = ("poly", rotated_box(120, 250, 100, 50, -3, 0.85))
        p["shin_l"] = ("poly", rotated_box(123, 344, 90, 40, -2, 0.9))
        p["foot_l"] = ("ellipse", (130, 398, 28, 10))
        for part in ["upper_arm", "forearm", "thigh", "shin"]:
            p[part + "_r"] = ("poly", mirror(p[part + "_l"][1]))
        for part in ["hand", "foot"]:
            cx, cy, rx, ry = p[part + "_l"][1]
            p[part + "_r"] = ("ellipse", (200 - cx, cy, rx, ry))
    if pose == "wide":
        # A belly and a chest drawn wider than tall, big flat feet.
        p["abdomen"] = ("poly", [(50, 156), (150, 156), (140, 214), (60, 214)])
        p["chest"] = ("poly", [(44, 84), (156, 84), (150, 160), (50, 160)])
        p["foot_l"] = ("ellipse", (126, 400, 26, 8))
        p["foot_r"] = ("ellipse", (74, 400, 26, 8))
    return p

HEADER = '''<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Created with Inkscape (http://www.inkscape.org/) -->
<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   width="100mm" height="%smm" viewBox="%s" version="1.1" id="svg8">
  <sodipodi:namedview id="base" pagecolor="#ffffff" inkscape:document-units="mm"/>
  <defs id="defs2"><path id="unused-guide" d="M 0,0 H 1000"/></defs>
'''

def write(name, parts, labels, layer_shift=(0, 0), view="0 0 200 420", height=210, style="inkscape"):
    out = [HEADER % (height, view)]
    out.append('  <g inkscape:label="Layer 1" inkscape:groupmode="layer" id="layer1" transform="translate(%g,%g)">\n' % layer_shift)
    for i, (part, (kind, geo)) in enumerate(parts.items()):
        label = labels(part, i)
        attrs = " ".join('%s="%s"' % kv for kv in label.items())
        stroke = 'style="fill:none;stroke:#000000;stroke-width:1.5"'
        if kind == "ellipse":
            cx, cy, rx, ry = geo
            cx, cy = cx - layer_shift[0], cy - layer_shift[1]
            out.append('    <ellipse %s %s cx="%.2f" cy="%.2f" rx="%.2f" ry="%.2f"/>\n' % (attrs, stroke, cx, cy, rx, ry))
        else:
            pts = [(x - layer_shift[0], y - layer_shift[1]) for x, y in geo]
            if style == "inkscape" and i % 3 == 0:
                out.append('    <polyline %s %s points="%s %.2f,%.2f"/>\n' % (attrs, stroke, " ".join("%.2f,%.2f" % q for q in pts), pts[0][0], pts[0][1]))
            elif i % 3 == 1:
                out.append('    <path %s %s d="%s"/>\n' % (attrs, stroke, curvy_path(pts)))
            else:
                out.append('    <path %s %s d="%s"/>\n' % (attrs, stroke, rel_path(pts)))
    out.append("  </g>\n</svg>\n")
    open(name, "w").write("".join(out))

standing = figure("standing")
# Labelled three ways, as editors label: an id, an Inkscape label, a data-part attribute.
def mixed_labels(part, i):
    if i % 3 == 0: return {"id": part}
    if i % 3 == 1: return {"id": "path%d" % (1000 + i), "inkscape:label": part.replace("_", " ").title()}
    return {"id": "shape%d" % i, "data-part": part}
write("standing_labelled.svg", standing, mixed_labels, layer_shift=(-12.5, 30))
# No labels at all: identified from the layout.
write("standing_unlabelled.svg", standing, lambda part, i: {"id": "path%d" % (2000 + i)}, layer_shift=(5, -7))
write("posed_unlabelled.svg", figure("posed"), lambda part, i: {"id": "path%d" % (3000 + i)}, view="0 -80 220 500", height=250)
write("wide_parts.svg", figure("wide"), mixed_labels)
write("heroic.svg", figure("heroic"), lambda part, i: {"id": part})
write("cartoon.svg", figure("cartoon"), lambda part, i: {"id": part})
