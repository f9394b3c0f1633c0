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


left = GetActiveViewOrCreate("RenderView")
layout = GetLayout(left)
if layout is None:  # pvpython: views made from Python belong to no layout yet
    layout = CreateLayout("lsc")
    AssignViewToLayout(view=left, layout=layout, hint=0)

particles = PVDReader(registrationName="particles.pvd", FileName=path("particles.pvd"))
_, shown = sphere_glyphs(particles, "particle spheres", left)
ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
shown.RescaleTransferFunctionToDataRange(True, False)
shown.SetScalarBarVisibility(left, True)

if os.path.exists(path("walls.pvd")):
    walls = PVDReader(registrationName="walls.pvd", FileName=path("walls.pvd"))
    _, wshown = sphere_glyphs(walls, "wall spheres", left)
    ColorBy(wshown, None)
    wshown.DiffuseColor = [0.6, 0.6, 0.6]
    wshown.AmbientColor = [0.6, 0.6, 0.6]

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.GoToLast()
left.ResetActiveCameraToNegativeX()
left.ResetCamera(False)

if os.path.exists(path("fields.vtr")):
    layout.SplitHorizontal(0, 0.5)
    right = CreateView("RenderView")
    AssignViewToLayout(view=right, layout=layout, hint=2)
    fields = XMLRectilinearGridReader(registrationName="fields.vtr", FileName=[path("fields.vtr")])
    fshown = Show(fields, right)
    fshown.SetRepresentationType("Surface")
    names = fields.CellData.keys()
    if names:
        ColorBy(fshown, ("CELLS", "phi" if "phi" in names else names[0]))
        fshown.RescaleTransferFunctionToDataRange(True, False)
        fshown.SetScalarBarVisibility(right, True)
    if os.path.exists(path("band.vtp")):
        band = XMLPolyDataReader(registrationName="band.vtp", FileName=[path("band.vtp")])
        bshown = Show(band, right)
        ColorBy(bshown, None)
        bshown.DiffuseColor = [0.0, 0.0, 0.0]
        bshown.AmbientColor = [0.0, 0.0, 0.0]
        bshown.LineWidth = 2.0
    right.ResetActiveCameraToNegativeX()
    right.ResetCamera(False)
    AddCameraLink(left, right, "lsc side views")

Render()
if screenshot:
    SaveScreenshot(screenshot, layout, ImageResolution=[1800, 700])
