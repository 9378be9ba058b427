# A scene with a bad field for `decant plan`'s error test: the table's size is negative.
name: bad_scene
robot: iiwa14
base: {position: [0, 0, 0], rpy: [0, 0, 0]}
table: {size: [0.8, -1.2, 0.04], position: [0.65, 0, 0.28]}
receiver: {container: receiver_bowl, position: [0.6, -0.25, 0.30], rpy: [0, 0, 0]}
source: {container: cup_wide, position: [0.6, 0.2, 0.30], rpy: [0, 0, 0]}
material: rice
fill_mass: 0.15
target_amount: 0.05
