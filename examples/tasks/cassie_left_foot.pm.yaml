# pm_dhj task for example-robot-data's Cassie (cassie_description/robots/cassie_v2.sdf):
# the left foot as the platform of the left leg, queried by its five motor values.
#   pm-dhj jacobian --model erd:cassie --task examples/tasks/cassie_left_foot.pm.yaml \
#       --q 0,0,0.4,-1.2,-1.5
# The pelvis is held (fixed_base), and so are the knee's leaf spring and the whole right leg.
# In this SDF the achilles rod has a revolute joint at the heel spring and a ball at the hip:
# with both leaf springs held, the knee loop (three revolute joints and a ball) cannot move,
# so the heel spring stays free as that loop's fourth joint. The foot moves on a
# 5-dimensional set of poses that is no set of pose coordinates: motion joints, and a
# selection of five rows.
platform: left-foot
motion: joints
fixed_base: true
actuated: [left-roll-op, left-yaw-op, left-pitch-op, left-knee-op, left-foot-op]
locked: [left-knee-shin-joint,
         right-roll-op, right-yaw-op, right-pitch-op, right-knee-op, right-knee-shin-joint,
         right-shin-tarsus-joint, right-tarsus-spring-joint, right-tarsus-crank-joint,
         right-crank-rod-joint, right-foot-op, right-achilles-spring-joint]
points:
  - {name: heel, link: left-foot, xyz: [0.0, 0.05, 0.0]}
  - {name: toe, link: left-foot, xyz: [0.1, -0.05, 0.0]}
  - {name: side, link: left-foot, xyz: [0.0, 0.0, 0.05]}
selection: "x@1; y@1; z@1; z@2; x@3"
