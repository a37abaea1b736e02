#!/usr/bin/python3
"""Renders a frame of `bbfem run` headless into a PNG: the deformed body
coloured by the displacement magnitude over its rest shape (a grey
wireframe), with the clamped region as a translucent slab.

    xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 \\
        examples/elephant/render.py OUT_DIR [--frame N] [--fixed-below Y] [--out PNG]

OUT_DIR is the run's output folder (the last frame of series.pvd is drawn
unless --frame is given), or a .vtu file. Needs Debian's python3-vtk9 (VTK
9.1); VTK's X11 render window needs a display, which xvfb-run provides
(package xvfb). The frames' points are the deformed positions and their
point data "displacement" gives the rest shape back.
"""
import argparse
import math
import os
import re
import sys

import vtk


def last_frame(out_dir, index=None):
    with open(os.path.join(out_dir, "series.pvd")) as f:
        entries = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', f.read())
    if not entries:
        sys.exit(f"{out_dir}/series.pvd: no frames")
    time, name = entries[-1] if index is None else entries[index]
    return float(time), os.path.join(out_dir, name)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("source", help="output folder of bbfem run, or a .vtu frame")
    p.add_argument("--frame", type=int, default=None, help="frame index in series.pvd (default: last)")
    p.add_argument("--fixed-below", type=float, default=-0.42,
                   help="height (y) below which the body is clamped, drawn as a slab")
    p.add_argument("--out", default="elephant.png")
    p.add_argument("--size", type=int, nargs=2, default=[800, 600])
    args = p.parse_args()

    if args.source.endswith(".vtu"):
        time, path = None, args.source
    else:
        time, path = last_frame(args.source, args.frame)

    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    disp = grid.GetPointData().GetArray("displacement")
    if disp is None:
        sys.exit(f"{path}: no point data 'displacement'")

    magnitude = vtk.vtkDoubleArray()
    magnitude.SetName("|u|")
    umax = 0.0
    for i in range(disp.GetNumberOfTuples()):
        u = disp.GetTuple3(i)
        m = math.sqrt(u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
        magnitude.InsertNextValue(m)
        umax = max(umax, m)
    grid.GetPointData().AddArray(magnitude)
    grid.GetPointData().SetActiveScalars("|u|")
    grid.GetPointData().SetActiveVectors("displacement")

    # Deformed surface, quadratic faces subdivided so they render curved.
    surface = vtk.vtkDataSetSurfaceFilter()
    surface.SetInputData(grid)
    surface.SetNonlinearSubdivisionLevel(2)
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputConnection(surface.GetOutputPort())
    normals.SetFeatureAngle(60)
    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.667, 0.0)
    lut.SetTableRange(0, umax if umax > 0 else 1)
    lut.Build()
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(normals.GetOutputPort())
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectColorArray("|u|")
    mapper.SetLookupTable(lut)
    mapper.SetScalarRange(0, umax if umax > 0 else 1)
    body = vtk.vtkActor()
    body.SetMapper(mapper)
    body.GetProperty().SetSpecular(0.2)

    # Rest shape: the points moved back by the displacement, as a wireframe
    # of the linear surface.
    rest = vtk.vtkWarpVector()
    rest.SetInputData(grid)
    rest.SetScaleFactor(-1.0)
    rest_surface = vtk.vtkDataSetSurfaceFilter()
    rest_surface.SetInputConnection(rest.GetOutputPort())
    rest_edges = vtk.vtkExtractEdges()
    rest_edges.SetInputConnection(rest_surface.GetOutputPort())
    rest_mapper = vtk.vtkPolyDataMapper()
    rest_mapper.SetInputConnection(rest_edges.GetOutputPort())
    rest_mapper.ScalarVisibilityOff()
    ghost = vtk.vtkActor()
    ghost.SetMapper(rest_mapper)
    ghost.GetProperty().SetColor(0.45, 0.45, 0.45)
    ghost.GetProperty().SetOpacity(0.35)

    # The clamped region: a slab under --fixed-below over the body's extent.
    b = grid.GetBounds()
    pad = 0.05 * max(b[1] - b[0], b[5] - b[4])
    slab = vtk.vtkCubeSource()
    slab.SetBounds(b[0] - pad, b[1] + pad, b[2] - pad, args.fixed_below, b[4] - pad, b[5] + pad)
    slab_mapper = vtk.vtkPolyDataMapper()
    slab_mapper.SetInputConnection(slab.GetOutputPort())
    floor = vtk.vtkActor()
    floor.SetMapper(slab_mapper)
    floor.GetProperty().SetColor(0.9, 0.6, 0.2)
    floor.GetProperty().SetOpacity(0.25)

    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("|u| [m]")
    bar.SetNumberOfLabels(4)
    bar.SetLabelFormat("%.3f")
    bar.SetWidth(0.09)
    bar.SetHeight(0.5)
    bar.SetPosition(0.88, 0.25)
    for prop in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        prop.SetColor(0.1, 0.1, 0.1)
        prop.ShadowOff()
        prop.ItalicOff()
        prop.SetFontSize(14)

    text = vtk.vtkTextActor()
    label = os.path.basename(path) if time is None else f"t = {time:.2f} s"
    text.SetInput(f"bbfem: P2 corotational elephant sagging under gravity, {label}, max |u| = {umax * 100:.1f} cm\n"
                  "grey: rest shape; orange: clamped feet")
    text.GetTextProperty().SetFontSize(15)
    text.GetTextProperty().SetColor(0.1, 0.1, 0.1)
    text.SetPosition(10, 10)

    renderer = vtk.vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    for actor in (ghost, body, floor):
        renderer.AddActor(actor)
    renderer.AddActor2D(bar)
    renderer.AddActor2D(text)
    camera = renderer.GetActiveCamera()
    cx, cy, cz = (b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2
    camera.SetFocalPoint(cx, cy, cz)
    camera.SetPosition(cx + 2.2, cy + 0.7, cz + 1.6)
    camera.SetViewUp(0, 1, 0)
    renderer.ResetCamera()
    camera.Zoom(1.25)

    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(*args.size)
    window.SetMultiSamples(4)
    window.AddRenderer(renderer)
    window.Render()
    capture = vtk.vtkWindowToImageFilter()
    capture.SetInput(window)
    capture.ReadFrontBufferOff()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(args.out)
    writer.SetInputConnection(capture.GetOutputPort())
    writer.Write()
    print(f"{args.out}: {path}, max |u| = {umax:.4g} m")


if __name__ == "__main__":
    main()
