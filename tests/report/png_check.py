#!/usr/bin/env python3
"""Fails (exit 1) on a blank or broken screenshot: decodes the PNG (8-bit RGB/RGBA, no external
libraries: zlib and the PNG filter rules), then requires ink (non-white pixels) spread over the page,
enough distinct colours for plots, and the report's own colours (the red limit line, a series colour).
Usage: png_check.py FILE.png"""
import struct, sys, zlib


def decode(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise SystemExit(f"{path}: unsupported PNG (depth {depth}, colour type {ctype})")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    w, h, bpp, rows = decode(sys.argv[1])
    ink, colours, bands = 0, set(), [0] * 10
    red = series = 0
    for y, row in enumerate(rows):
        for x in range(0, w * bpp, bpp):
            r, g, b = row[x], row[x + 1], row[x + 2]
            if r < 240 or g < 240 or b < 240:
                ink += 1
                bands[y * 10 // h] += 1
            colours.add((r >> 3, g >> 3, b >> 3))
            if r > 180 and g < 60 and b < 60:
                red += 1
            if r < 60 and 90 < g < 150 and b > 150:  # #1f77b4, the first region's series
                series += 1
    total = w * h
    print(f"{sys.argv[1]}: {w}x{h}, ink {ink / total:.3%}, {len(colours)} colours, red {red} px, series {series} px, "
          f"ink per tenth of the height {bands}")
    problems = []
    if ink < 0.02 * total:
        problems.append("almost blank (less than 2 % of the pixels are not white)")
    if len(colours) < 20:
        problems.append("too few colours for a page with plots")
    if red < 50:
        problems.append("no red limit line drawn")
    if series < 50:
        problems.append("no plotted series in the first region's colour")
    if sum(1 for b in bands[:5] if b > 0) < 5:
        problems.append("the top half of the page has empty bands (broken layout)")
    if problems:
        raise SystemExit("; ".join(problems))


main()
