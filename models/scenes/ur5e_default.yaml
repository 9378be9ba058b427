# Default UR5e scene: the arm stands on the table's near edge, turned so that its outstretched
# zero pose (-x of base_link) points across the table; a wide cup of rice (source, left) and a
# bowl (receiver, right) stand within reach, 0.5 m in front.
name: ur5e_default
robot: ur5e
base: {position: [0, 0, 0], rpy: [0, 0, 3.141592653589793]}
initial_joints: [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]
table: {size: [0.6, 1.0, 0.04], position: [0.6, 0, -0.12]}
receiver: {container: receiver_bowl, position: [0.5, -0.22, -0.10], rpy: [0, 0, 0]}
source: {container: cup_wide, position: [0.5, 0.2, -0.10], rpy: [0, 0, 0]}
material: rice
fill_mass: 0.15
target_amount: 0.05
