# Default Panda scene: a table in front of the arm at the height of its base, a wide cup of rice
# (source, left) and a bowl (receiver, right) 0.5 m in front; the arm starts in Franka's "ready"
# pose, the hand pointing down above the table.
name: panda_default
robot: panda
base: {position: [0, 0, 0], rpy: [0, 0, 0]}
initial_joints: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
table: {size: [0.6, 1.0, 0.04], position: [0.6, 0, -0.02]}
receiver: {container: receiver_bowl, position: [0.5, -0.22, 0.0], rpy: [0, 0, 0]}
source: {container: cup_wide, position: [0.5, 0.2, 0.0], rpy: [0, 0, 0]}
material: rice
fill_mass: 0.15
target_amount: 0.05
