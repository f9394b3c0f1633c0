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
ACC_SCENE ?= pipelines/quick.toml
ACC_MU    ?= 0.4

# The quick study's configuration (20 steps per contact, E = 10 MPa, x
# length 5 d_p): a member of every sweep below, run once.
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
dt_rods.reference := dt_rods/spc40
dt_rods.points := $(foreach n,10 20 40,dt_rods/spc$(n))
$(foreach n,10 20 40,$(eval dt_rods/spc$(n).ars := 5)$(eval dt_rods/spc$(n).seeds := 1)\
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

ACC_SWEEPS := stiffness size dt dt_rods
# Each point once, in the order of the sweeps.
acc_uniq = $(if $(1),$(firstword $(1)) $(call acc_uniq,$(filter-out $(firstword $(1)),$(1))))
ACC_POINTS := $(call acc_uniq,$(foreach w,$(ACC_SWEEPS),$($(w).points)))

# accuracy-quick: the same machinery on the tiny test scene, in a few minutes.
ACCQ_SCENE := pipelines/tiny.toml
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
