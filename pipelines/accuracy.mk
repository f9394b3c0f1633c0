# The accuracy sweeps (docs/accuracy.md), included by Makefile.runs.
#
# A point is <sweep>/<name>: one case (friction ACC_MU, the aspect ratios
# <point>.ars) with the seeds <point>.seeds, run with the stages of
# Makefile.runs on the scene ACC_SCENE, the flags <point>.set for every stage
# and <point>.shear for the shear stage only (points that differ only there
# share the same fill: generate and fill are deterministic). Each sweep names
# its reference point, against which the others' errors are measured at
# equal strain (every point of a sweep shears for the same time).
# tools/lsc-accuracy reads what each point actually used from its files.

# The quick study's reduced cell (x length 5 d_p, E = 10 MPa), 14 s of shear
# with the window 8-14 s.
ACC_SCENE ?= $(SHARE)pipelines/quick.toml
ACC_MU    ?= 0.4

# The sweeps on ACC_SCENE (and accuracy-quick's) run on the wall and step
# they were measured with, the defaults before 2026-12-24: the square
# lattice, 20 steps per contact, the overlap guard at half a radius (every
# stage; a point's own flags come after and win). So a rerun reproduces
# data/accuracy/, and each sweep moves one setting from one base.
ACC_PIN := --set cell.wall_lattice=square --set cell.split_row_density=1 --set run.steps_per_contact=20 \
  --set run.max_overlap=0.5
# The quick study's configuration (E = 10 MPa, x length 5 d_p) with ACC_PIN:
# a member of every sweep below, run once.
base.ars := 1
base.seeds := 1 2 3

# Time step: steps per Hertz contact time (at run.reference_speed = 1 m/s).
# Spheres at 14 s of shear; rods at 8 s (window 4-8 s) to keep the sweep near
# two hours, and without the costliest 80.
ROD_SHORT := --set shear.end_time=8.0 --set coarsegrain.window=[4.0,8.0] --set shear.checkpoint_interval=4.0
dt.reference := dt/spc80
dt.points := dt/spc10 base dt/spc40 dt/spc80
$(foreach n,10 40 80,$(eval dt/spc$(n).ars := 1)$(eval dt/spc$(n).seeds := 1 2)\
  $(eval dt/spc$(n).shear := --set run.steps_per_contact=$(n)))
# Rods: 10 steps per contact (2.3e-5 s, about the 2e-5 s LIGGGHTS and LAMMPS
# users take) is refused by the engine's step bound (1.65e-5 s: the damping
# rate of the smallest pair at 50 % overlap). 15 steps (1.55e-5 s) was run
# and stopped by the overlap guard at t = 0.53 s: a rod sphere pressed into
# the bottom wall sphere beside the split to half its radius
# (docs/accuracy.md). So 20 and 40.
dt_rods.reference := dt_rods/spc40
dt_rods.points := $(foreach n,20 40,dt_rods/spc$(n))
$(foreach n,20 40,$(eval dt_rods/spc$(n).ars := 5)$(eval dt_rods/spc$(n).seeds := 2)\
  $(eval dt_rods/spc$(n).set := $(ROD_SHORT))$(eval dt_rods/spc$(n).shear := --set run.steps_per_contact=$(n)))

# Stiffness: Young's modulus of particles and walls, from the fill on (the
# default time-step rule follows E: dt ~ E^(-2/5)).
stiffness.reference := base
stiffness.points := stiffness/E1MPa stiffness/E2.5MPa base
$(foreach p,stiffness/E1MPa stiffness/E2.5MPa,$(eval $(p).ars := 1)$(eval $(p).seeds := 1 2))
stiffness/E1MPa.set := --set material.youngs=1e6
stiffness/E2.5MPa.set := --set material.youngs=2.5e6

# System size: the periodic x length in d_p, N scaled with it (900 per 5 d_p).
size.reference := size/x25
size.points := base size/x10 size/x25
size/x10.ars := 1
size/x10.seeds := 1 2 3
size/x10.set := --set cell.size=[10,25,20] --set particles.count=1800
size/x25.ars := 1
size/x25.seeds := 1 2
size/x25.set := --set cell.size=[25,25,20] --set particles.count=4500

# Time-step rule from the collision speeds measured in the sheared bed: the
# fastest normal relative speed of a contact in base's window snapshots is
# 0.025-0.051 m/s (rods at mu = 0.8: 0.046 m/s); about twice it, 0.1 m/s, as the
# rule's reference speed (t_c ~ v^(-1/5): dt 1.58x the 1 m/s rule's). The
# fill keeps the 1 m/s rule (particles fall at up to ~2 m/s).
dt.points += dt/v0.1
dt/v0.1.ars := 1
dt/v0.1.seeds := 1 2
dt/v0.1.shear := --set run.reference_speed=0.1
# (For rods the same rule, 1.8e-5 s, lies beyond the step bound: refused.)

# Integrator: velocity Verlet whose damping and friction forces see the
# velocities predicted for the step's end (the default) against the same
# scheme with the half-step velocities (LAMMPS's and LIGGGHTS's), at equal
# cost (the same steps) and at 40 steps per contact.
integrator.reference := dt/spc80
integrator.points := base dt/half_spc20 dt/spc40 dt/half_spc40 dt/spc80
$(foreach n,20 40,$(eval dt/half_spc$(n).ars := 1)$(eval dt/half_spc$(n).seeds := 1 2)\
  $(eval dt/half_spc$(n).shear := --set run.steps_per_contact=$(n) --set run.damping_velocity=half_step))

# Coarse-graining of base's runs: exact overlaps, centre binning and the
# Lucy kernel (radius <d>) at cell sizes <d>/4, <d>/2 (the default) and <d>,
# against the finest exact grid; and the width of the A and B columns.
CG_POINTS := exact_h1.9 exact_h7.6 centre_h1.9 centre_h3.8 centre_h7.6 lucy_h1.9 lucy_h3.8
cg.reference := cg/exact_h1.9
cg.points := cg/exact_h1.9 base cg/exact_h7.6 cg/centre_h1.9 cg/centre_h3.8 cg/centre_h7.6 cg/lucy_h1.9 cg/lucy_h3.8
$(foreach p,$(CG_POINTS) column5 column20,$(eval cg/$(p).ars := 1)$(eval cg/$(p).seeds := 1 2 3)$(eval cg/$(p).from := base))
cg_h = --set coarsegrain.cell_size=$(1)e-3
cg/exact_h1.9.cg := $(call cg_h,1.9)
cg/exact_h7.6.cg := $(call cg_h,7.6)
$(foreach h,1.9 3.8 7.6,$(eval cg/centre_h$(h).cg := --set coarsegrain.method=centre $(call cg_h,$(h))))
$(foreach h,1.9 3.8,$(eval cg/lucy_h$(h).cg := --set coarsegrain.method=lucy $(call cg_h,$(h))))
columns.reference := cg/column5
columns.points := cg/column5 base cg/column20
cg/column5.cg := --set profiles.column_width=0.005
cg/column20.cg := --set profiles.column_width=0.02

# Rods' step on the paper scene (dense rows beside the split, where no rod
# locks), with the accepted overlap at a quarter radius so that the step
# bound admits 10 steps per contact (2.33e-5 s against 1.65e-5 s at half a
# radius): 10, 15, 20 and 40 steps per contact, two fills, 15 s of shear
# (window 7.5-15 s). Its own target, make -f Makefile.runs accuracy-rods
# (~1.8 core-hours), because its scene is not ACC_SCENE.
RODSTEP_SCENE ?= $(SHARE)pipelines/paper.toml
RODSTEP_SET := --set run.max_overlap=0.25 --set shear.min_strain_before_window=0 --set shear.stop_steady_strain=0 \
  --set shear.end_time=15 --set coarsegrain.window=[7.5,15] --set shear.checkpoint_interval=5
rodstep.reference := rodstep/spc40
rodstep.points := $(foreach n,10 15 20 40,rodstep/spc$(n)) rodstep/spc10_fill
$(foreach n,10 15 20 40,$(eval rodstep/spc$(n).ars := 5)$(eval rodstep/spc$(n).seeds := 1 2)\
  $(eval rodstep/spc$(n).set := $(RODSTEP_SET))$(eval rodstep/spc$(n).shear := --set run.steps_per_contact=$(n)))
# 10 steps per contact in every stage, the fill too (three fills).
rodstep/spc10_fill.ars := 5
rodstep/spc10_fill.seeds := 1 2 3
rodstep/spc10_fill.set := $(RODSTEP_SET) --set run.steps_per_contact=10

# Spheres at 10 and 15 steps per contact, three fills each, against 80:
# where the spheres' default lies on the Pareto front of cost and error.
dt/spc15.ars := 1
dt/spc15.seeds := 1 2 3
dt/spc15.shear := --set run.steps_per_contact=15
dt/spc10.seeds := 1 2 3
# ... and 15 in every stage, the fill (impacts up to ~2 m/s) too.
dt/spc15_fill.ars := 1
dt/spc15_fill.seeds := 1 2 3
dt/spc15_fill.set := --set run.steps_per_contact=15
dt_spheres.reference := dt/spc80
dt_spheres.points := dt/spc10 dt/spc15 dt/spc15_fill base dt/spc80

# Precision: the mixed-precision pair kernel (run.precision = "mixed", the
# default) against double at equal strain, spheres (six fills): on the
# same fills (double; only the shear differs), and mixed in every stage
# (the fill too). Rods at 20 steps per contact (three fills), on the same fills.
precision.reference := precision/double
precision.points := precision/double precision/mixed precision/mixed_fill
$(foreach p,double mixed mixed_fill,$(eval precision/$(p).ars := 1)$(eval precision/$(p).seeds := 1 2 3 4 5 6))
precision/double.set := --set run.precision=double
precision/mixed.set := --set run.precision=double
precision/mixed.shear := --set run.precision=mixed
precision/mixed_fill.set := --set run.precision=mixed
precision_rods.reference := precision_rods/double
precision_rods.points := precision_rods/double precision_rods/mixed
$(foreach p,double mixed,$(eval precision_rods/$(p).ars := 5)$(eval precision_rods/$(p).seeds := 1 2 3)\
  $(eval precision_rods/$(p).set := $(ROD_SHORT) --set run.precision=double))
precision_rods/double.shear := --set run.steps_per_contact=20
precision_rods/mixed.shear := --set run.steps_per_contact=20 --set run.precision=mixed

ACC_SWEEPS := stiffness size dt dt_spheres cg columns integrator dt_rods precision precision_rods
# Each point once, in the order of the sweeps.
acc_uniq = $(if $(1),$(firstword $(1)) $(call acc_uniq,$(filter-out $(firstword $(1)),$(1))))
ACC_POINTS := $(call acc_uniq,$(foreach w,$(ACC_SWEEPS),$($(w).points)))

# accuracy-quick: the same machinery on the tiny test scene, in a few minutes.
ACCQ_SCENE := $(SHARE)pipelines/tiny.toml
dtq.points := dtq/spc10 dtq/spc20 dtq/spc40
stiffq.points := stiffq/E0.5MPa dtq/spc20
$(foreach n,10 20 40,$(eval dtq/spc$(n).ars := 1)$(eval dtq/spc$(n).seeds := 1 2)\
  $(eval dtq/spc$(n).shear := --set run.steps_per_contact=$(n)))
dtq.reference := dtq/spc40
stiffq/E0.5MPa.ars := 1
stiffq/E0.5MPa.seeds := 1 2
stiffq/E0.5MPa.set := --set material.youngs=5e5
stiffq.reference := dtq/spc20
ACCQ_SWEEPS := dtq stiffq
ACCQ_POINTS := $(call acc_uniq,$(foreach w,$(ACCQ_SWEEPS),$($(w).points)))
