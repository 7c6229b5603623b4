# World facts of the APPLE platform, read by apple::catalog (include/apple/catalog/catalog.hpp) and
# used by the simulator, perception and the skills. Sources: shared/FACTS.md and the paper; values
# marked ASSUMED were not published. Units: m, kg. Every key is required.

pallets:
  eur:  # EPAL 1: fork pockets 382.5 mm on the long side (22-122 mm high), 227.5 mm on the short side
    length: 1.2
    width: 0.8
    height: 0.144
    board: 0.022
    block_x: [0.145, 0.145, 0.145]
    block_y: [0.100, 0.145, 0.100]
    bottom_boards_along_x: true
    mass: 25.0
  eur_half:  # 800 x 600 mm, 130 mm high as in the authors' model; block layout ASSUMED (a EUR pallet cut across)
    length: 0.8
    width: 0.6
    height: 0.13
    board: 0.022
    block_x: [0.100, 0.145, 0.100]
    block_y: [0.100, 0.100, 0.100]
    bottom_boards_along_x: false
    mass: 9.0  # ASSUMED

goods:
  bottle: {radius: 0.033, height: 0.25, mass: 0.85}   # 0.5 l beer bottle
  can: {radius: 0.033, height: 0.168, mass: 0.53}     # 0.5 l beer can

truck:  # Linde CitiTruck; base frame at the fixed (fork-wheel) axle, x towards the steer wheel
  wheelbase: 1.19
  drive_wheel_diameter: 0.16
  footprint: {x_min: -0.2, x_max: 1.9, half_width: 0.3}
  footprint_loaded: {x_min: 0.2, x_max: 1.8, half_width: 0.5}
  mast_front_x: 1.14       # ASSUMED: load backrest face
  fork_top_z: 0.12         # ASSUMED: forks carrying a pallet, 12 mm of its legs off the floor
  fork_lowest_z: 0.085     # ASSUMED: lowered pallet-truck forks, below the pockets of EUR pallets
  fork_highest_z: 0.205    # ASSUMED: 120 mm of lift
  fork_lift_speed: 0.05    # ASSUMED
  fork_center_y: 0.12      # ASSUMED
  fork_width: 0.1          # ASSUMED
  fork_thickness: 0.025    # ASSUMED
  fork_length: 1.34        # ASSUMED
  load_center_x: 0.75      # ASSUMED: centre of a pallet on the forks
  fork_camera: {x: 1.12, y: 0.0, z: 0.32, pitch_down: 0.3}  # ASSUMED: a depth camera (palm camera class) at the
                           # backrest between the forks, looking backwards: it sees a pallet front from 4 m to 0.5 m

gripper:  # Velvet Fingers 2 (models/apple/apple_iiwa14_vf2.xml has the same geometry)
  palm_link: palm
  fingers:
    pivot_x: 0.121         # pivots in front of the palm origin
    pivot_y: 0.016         # half the 32 mm between the pivots
    finger_length: 0.15
    phalanx_length: 0.075
    pad_offset: 0.014
    back_offset: 0.008
    palm_front: 0.12
  open_finger_spheres:     # round the phalanx's mid-line: they cover its thickness, not its 64 mm height
    per_finger: 6
    radius: 0.014
    step: 0.025
    tip_inset: 0.01
    forward: 0.003

arm:  # KUKA LBR iiwa 14 R820 (models/apple/apple_iiwa14.urdf)
  base_link: iiwa_link_0
  shoulder_link: iiwa_link_2
  wrist_link: iiwa_link_6
  capsule_groups:
    guarded: [iiwa_link_3, iiwa_link_4, iiwa_link_5, iiwa_link_6, iiwa_link_7, palm]  # can reach goods and the truck
    near_held_object: [iiwa_link_0, iiwa_link_1, iiwa_link_2, iiwa_link_3, iiwa_link_4, iiwa_link_5]  # a held object can meet them; the wrist and gripper hold it
    gripper_body: [palm]
