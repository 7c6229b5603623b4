# The embedded default scenario of `apple run`: the truck beside a storage pallet of bottles, its
# EUR half-pallet empty. Paths are relative to the repository root (or to --root).
name: default
seed: 1
robot:
  urdf: models/apple/apple_iiwa14.urdf
  # rad, joints 1-7: the arm folded over the forks, palm facing down.
  initial_joint_positions: [0.0, 0.6, 0.0, -1.4, 0.0, 1.0, 0.0]
