# pm_dhj conformance task for Gepetto example-parallel-robots robots/5bar_linkage (BSD-3, not
# copied here: the suite reads it from $PM_DHJ_EXAMPLE_PARALLEL_ROBOTS). Written for pm_dhj.
# The effector of the planar five-bar is the platform; it translates in the plane (TyTz),
# its rotation is solved. Two points 10 mm either side of its centre.
platform: effector
motion: TyTz
points:
  - {name: P1, link: effector, xyz: [0.01, 0.0, 0.0]}
  - {name: P2, link: effector, xyz: [-0.01, 0.0, 0.0]}
selection: "y@(1,2); z@(1,2)"
