"""ParaView view of an lsc-vtk export (docs/vtk.md).

Left: every sphere as a sphere glyph scaled by its radius, coloured by
|velocity|, walls grey. Right: the coarse-grained y-z field slice (fields.vtr,
colour by packing fraction phi) with the shear-band centre and edges
(band.vtp). Both seen along -x (y to the right, z up), at the last snapshot.

    pvpython pipelines/paraview_state.py VTK_DIR [screenshot.png]
    paraview --script=pipelines/paraview_state.py    (VTK_DIR from $LSC_VTK_DIR)
"""
import os
import sys

from paraview.simple import *  # noqa: F401,F403

args = [a for a in sys.argv[1:] if not a.startswith("-")]
vtk_dir = args[0] if args else os.environ.get("LSC_VTK_DIR", "vtk")
screenshot = args[1] if len(args) > 1 else None


def path(name):
    return os.path.join(vtk_dir, name)


def sphere_glyphs(source, name, view):
    g = Glyph(registrationName=name, Input=source, GlyphType="Sphere")
    g.ScaleArray = ["POINTS", "radius"]
    g.ScaleFactor = 2.0  # the glyph sphere has radius 0.5
    g.OrientationArray = ["POINTS", "No orientation array"]
    g.GlyphMode = "All Points"
    g.GlyphType.ThetaResolution = 16
    g.GlyphType.PhiResolution = 12
    return g, Show(g, view)


def solid(shown, rgb):
    """One colour, no array (ColorBy(shown, None) fails in ParaView 5.11 on a
    representation that was never coloured by an array)."""
    shown.ColorArrayName = ["POINTS", ""]
    shown.DiffuseColor = rgb
    shown.AmbientColor = rgb


def colour_bar(shown, view, array, title):
    """The representation's colour bar: titled with units, at the right edge
    of the view, a third of its height; the camera (frame()) leaves that
    strip free of the cell."""
    shown.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(GetColorTransferFunction(array), view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.ScalarBarLength = 0.33
    bar.TitleFontSize = 10
    bar.LabelFontSize = 9
    bar.RangeLabelFormat = "%-#6.3g"
    try:
        bar.WindowLocation = "Any Location"  # ParaView >= 5.10
    except (AttributeError, ValueError):
        bar.WindowLocation = "AnyLocation"
    bar.Position = [0.86, 0.08]


def frame(view):
    """Side view along -x, the cell in the left 80 % of the view."""
    view.ViewSize = [900, 700]
    view.CameraParallelProjection = 1  # a side view without perspective
    view.ResetActiveCameraToNegativeX()
    view.ResetCamera(False)
    camera = view.GetActiveCamera()
    camera.Zoom(0.8)  # the cell at 80 % of the view (Dolly does nothing in parallel projection)
    # Shift the cell to the left: move camera and focal point along +y.
    shift = 0.12 * camera.GetParallelScale() * 2 if view.CameraParallelProjection else 0
    if shift:
        fp, pos = list(camera.GetFocalPoint()), list(camera.GetPosition())
        fp[1] += shift
        pos[1] += shift
        camera.SetFocalPoint(fp)
        camera.SetPosition(pos)


left = GetActiveViewOrCreate("RenderView")
layout = GetLayout(left)  # GetActiveViewOrCreate puts the view in a layout

particles = PVDReader(registrationName="particles.pvd", FileName=path("particles.pvd"))
_, shown = sphere_glyphs(particles, "particle spheres", left)
ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
shown.RescaleTransferFunctionToDataRange(True, False)
colour_bar(shown, left, "velocity", "|v| [m/s]")

if os.path.exists(path("walls.pvd")):
    walls = PVDReader(registrationName="walls.pvd", FileName=path("walls.pvd"))
    _, wshown = sphere_glyphs(walls, "wall spheres", left)
    solid(wshown, [0.6, 0.6, 0.6])

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.GoToLast()
frame(left)

if os.path.exists(path("fields.vtr")):
    layout.SplitHorizontal(0, 0.5)
    right = CreateView("RenderView")
    AssignViewToLayout(view=right, layout=layout, hint=2)
    fields = XMLRectilinearGridReader(registrationName="fields.vtr", FileName=[path("fields.vtr")])
    fshown = Show(fields, right)
    fshown.SetRepresentationType("Surface")
    names = fields.CellData.keys()
    if names:
        name = "phi" if "phi" in names else names[0]
        ColorBy(fshown, ("CELLS", name))
        fshown.RescaleTransferFunctionToDataRange(True, False)
        colour_bar(fshown, right, name, "packing fraction phi [1]" if name == "phi" else name)
    if os.path.exists(path("band.vtp")):
        band = XMLPolyDataReader(registrationName="band.vtp", FileName=[path("band.vtp")])
        bshown = Show(band, right)
        solid(bshown, [0.0, 0.0, 0.0])
        bshown.LineWidth = 2.0
    frame(right)
    AddCameraLink(left, right, "lsc side views")

Render()
if screenshot:
    SaveScreenshot(screenshot, layout, ImageResolution=[1800, 700])
