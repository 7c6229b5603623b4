# The embedded default scenario of `apple run` and `apple sim`: the truck beside a storage pallet of
# 8 bottles, its EUR half-pallet empty. Schema: docs/simulation.md. Paths are relative to the
# repository root (or to --root). Poses [x, y, yaw] in m and rad in the hall frame.
name: default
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
    pose: [0.65, -1.25, 0.0]
    # 0.24 m between the bottles of a row: the fully open fingers, closing on a bottle, sweep up to
    # 0.2 m to either side of it (docs/pick_place.md, "Closing sweep"); a denser grid is refused.
    goods: {type: bottle, rows: 2, columns: 4, pitch: [0.24, 0.15]}
palm_camera:
  noise: true
