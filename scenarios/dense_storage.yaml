# The truck beside a densely packed storage pallet of 24 bottles (0.1 m pitch), its EUR half-pallet
# empty: the simulator's tests and benchmark (contacts, sleeping, detection of many goods). The
# mission refuses this grid with its reasons: the open fingers would sweep the neighbours and no
# pre-shape of the 22 mm fingers fits the 34 mm gaps with the pull-in (docs/pick_place.md, "Clutter").
# Schema: docs/simulation.md. Paths are relative to the
# repository root (or to --root). Poses [x, y, yaw] in m and rad in the hall frame.
name: dense_storage
seed: 1
physics:
  timestep: 0.002
  sleep: true   # goods at rest are frozen until something moves near them (docs/simulation.md)
robot:
  urdf: models/apple/apple_iiwa14.urdf
  mjcf: models/apple/apple_iiwa14_vf2.xml
  mjcf_actuation: models/apple/apple_iiwa14_vf2_actuation.xml
  # rad, joints 1-7: the palm camera about 0.7 m from the storage pallet's bottles, looking down at them.
  initial_joint_positions: [-0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0]
  initial_opening: 0.0
truck:
  pose: [0.0, 0.0, 0.0]
  half_pallet: true
hall:
  size: [24.0, 16.0]
  wall_height: 4.0
  pillars: [[-4.0, -4.0], [4.0, -4.0], [-4.0, 4.0], [4.0, 4.0]]
  racks: [[-2.0, -7.2, 0.0], [2.0, -7.2, 0.0], [-2.0, 7.2, 0.0], [2.0, 7.2, 0.0]]
pallets:
  - name: storage
    type: eur
    pose: [0.55, -1.25, 0.0]
    goods: {type: bottle, rows: 4, columns: 6, pitch: 0.1}
palm_camera:
  noise: true
