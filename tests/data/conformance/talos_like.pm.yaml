# pm_dhj conformance task for Gepetto example-parallel-robots robots/talos_like (BSD-3, not
# copied here: the suite reads it from $PM_DHJ_EXAMPLE_PARALLEL_ROBOTS). Written for pm_dhj.
# The foot is the platform; a leg's foot moves on no set of pose coordinates: motion joints.
platform: foot
motion: joints
points:
  - {name: p1, link: foot, xyz: [0.02, 0.0, 0.0]}
  - {name: p2, link: foot, xyz: [0.0, 0.02, 0.0]}
  - {name: p3, link: foot, xyz: [0.0, 0.0, 0.02]}
selection: "x@1; y@3; z@1; z@2; z@3; x@2"
