# pm_dhj conformance task for Gepetto example-parallel-robots robots/5bar_linkage_iso3d (BSD-3, not
# copied here: the suite reads it from $PM_DHJ_EXAMPLE_PARALLEL_ROBOTS). Written for pm_dhj.
# The effector of the planar five-bar is the platform; it translates in the plane (TxTz),
# its rotation is solved. Two points 10 mm either side of its centre.
platform: effector
motion: TxTz
points:
  - {name: P1, link: effector, xyz: [0.01, 0.0, 0.0]}
  - {name: P2, link: effector, xyz: [-0.01, 0.0, 0.0]}
selection: "x@(1,2); z@(1,2)"
