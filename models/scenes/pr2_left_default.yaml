# Default PR2 left-arm scene (base = torso_lift_link, torso raised): a table 0.35 m below the
# torso lift link, a wide cup of rice (source) on the left of a bowl (receiver), as in the
# papers' left-hand setups.
name: pr2_left_default
robot: pr2_left
base: {position: [0, 0, 0], rpy: [0, 0, 0]}
initial_joints: [1.0, 0.0, 1.5708, -1.4, 1.5708, -0.4, 0]
table: {size: [0.7, 1.2, 0.04], position: [0.70, 0.15, -0.37]}
receiver: {container: receiver_bowl, position: [0.62, 0.05, -0.35], rpy: [0, 0, 0]}
source: {container: cup_wide, position: [0.55, 0.40, -0.35], rpy: [0, 0, 0]}
material: rice
fill_mass: 0.15
target_amount: 0.05
