# The shipped iiwa14 scene with the source 2.5 m in front of the robot, beyond its reach: every
# grasp sample is invalid, so `decant plan grasp` fails (NO_IK_SOLUTION, exit 1).
name: unreachable_source
robot: iiwa14
base: {position: [0, 0, 0], rpy: [0, 0, 0]}
initial_joints: [0, 0.5, 0, -1.2, 0, 1.0, 0]
table: {size: [0.8, 1.2, 0.04], position: [0.65, 0, 0.28]}
receiver: {container: receiver_bowl, position: [0.6, -0.25, 0.30], rpy: [0, 0, 0]}
source: {container: cup_wide, position: [2.5, 0.2, 0.30], rpy: [0, 0, 0]}
material: rice
fill_mass: 0.15
target_amount: 0.05
obstacles:
  - name: cereal_box
    position: [0.92, -0.40, 0.441]
    shapes:
      - {name: box, box: {size: [0.07, 0.19, 0.28]}}
