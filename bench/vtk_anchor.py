#!/usr/bin/python3
"""The VTK anchors of bench/compare.sh on one .mha label volume, timed in-process (the read is
timed apart). Prints one JSON line: read_s, fe_s / fe_triangles (vtkDiscreteFlyingEdges3D, every
label 1..L in one pass) and sinc_s (vtkWindowedSincPolyDataFilter on that output with 3D Slicer's
closed-surface settings: smoothing factor 0.5 -> pass band 10^(-4 * 0.5) = 0.01, 20 iterations,
boundary and feature-edge smoothing off, non-manifold smoothing on, normalised coordinates; as in
Slicer's vtkBinaryLabelmapToClosedSurfaceConversionRule, except that Slicer runs it per segment
unless joint smoothing is chosen: here all labels are smoothed jointly, in one filter).
    vtk_anchor.py VOLUME.mha LABELS THREADS
"""
import json
import sys
import time

import vtk

path, labels, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
vtk.vtkSMPTools.Initialize(threads)
t0 = time.perf_counter()
reader = vtk.vtkMetaImageReader()
reader.SetFileName(path)
reader.Update()
t1 = time.perf_counter()
fe = vtk.vtkDiscreteFlyingEdges3D()
fe.SetInputData(reader.GetOutput())
fe.GenerateValues(labels, 1, labels)
fe.ComputeNormalsOff()
fe.ComputeGradientsOff()
fe.ComputeScalarsOn()
fe.Update()
t2 = time.perf_counter()
sinc = vtk.vtkWindowedSincPolyDataFilter()
sinc.SetInputData(fe.GetOutput())
sinc.SetNumberOfIterations(20)
sinc.SetPassBand(10 ** (-4.0 * 0.5))
sinc.BoundarySmoothingOff()
sinc.FeatureEdgeSmoothingOff()
sinc.NonManifoldSmoothingOn()
sinc.NormalizeCoordinatesOn()
sinc.Update()
t3 = time.perf_counter()
print(json.dumps({"read_s": t1 - t0, "fe_s": t2 - t1, "fe_triangles": fe.GetOutput().GetNumberOfPolys(),
                  "sinc_s": t3 - t2, "smp_backend": vtk.vtkSMPTools.GetBackend()}))
