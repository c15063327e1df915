"""Counts the pixels of given colours in a PNG screenshot (read with VTK's vtkPNGReader).

usage: check_report_screenshot.py SHOT.png RRGGBB [RRGGBB ...]
Prints one JSON object: {"width": W, "height": H, "counts": {"rrggbb": n, ...}}; a pixel counts
when every channel is within 2 of the colour (browsers may round colour conversions).
"""
import json
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main():
    reader = vtk.vtkPNGReader()
    reader.SetFileName(sys.argv[1])
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(-1, image.GetNumberOfScalarComponents())
    rgb = pixels[:, :3].astype(np.int32)
    counts = {}
    for hexcolor in sys.argv[2:]:
        c = np.array([int(hexcolor[i:i + 2], 16) for i in (0, 2, 4)], dtype=np.int32)
        counts[hexcolor] = int(np.count_nonzero(np.all(np.abs(rgb - c) <= 2, axis=1)))
    print(json.dumps({"width": w, "height": h, "counts": counts}))


if __name__ == "__main__":
    main()
