# The default tabletop scene (format: notebooks_docs/scene-format.md, schema:
# schemas/tactex-scene-1.schema.json). Embedded in the tools and used by the tests as the canonical
# scene (tactex::test::defaultScene()).
#
# Five procedural objects on a 1.2 m x 0.8 m table, all in the camera's view, within the robot's
# reach annulus (0.25..0.85 m around the base at [0, -0.55]) and at least ~6 cm apart so that the
# gripper fits between any two of them:
#   book    a flat box, lying down
#   cereal  a tall, narrow box (the one that occludes)
#   can     a cylinder: symmetric, its yaw is unobservable
#   mug     a cup with a handle: concave, the hard case (its collision is the mug's convex pieces)
#   stone   a superquadric fixed to the table (static): an obstacle that cannot be pushed
# Units: metres, kilograms, degrees (yaw_deg); colours are 8-bit RGB.
format: tactex-scene/1

table: {size: [1.2, 0.8], thickness: 0.04, friction: 0.5, color: [150, 120, 90]}

camera: {width: 640, height: 480, fx: 570.3, fy: 570.3, cx: 319.5, cy: 239.5,
         position: [0.0, -0.9, 0.9], look_at: [0.0, 0.0, 0.0]}

sensor: {model: structured_light, baseline: 0.075, noise: kinect, min_range: 0.5, max_range: 3.5}

robot: {base: [0.0, -0.55], reach_min: 0.25, reach_max: 0.85, max_push_force: 20.0,
        gripper: {finger_radius: 0.008, finger_gap: 0.05, finger_length: 0.05}}

objects:
  - id: book
    shape: {type: box, size: [0.21, 0.15, 0.04]}
    pose: {x: -0.20, y: -0.02, yaw_deg: 20}
    mass: 0.35
    friction: 0.5
    color: [180, 40, 40]

  - id: cereal
    shape: {type: box, size: [0.19, 0.07, 0.28]}
    pose: {x: 0.02, y: 0.22, yaw_deg: -10}
    mass: 0.40
    friction: 0.5
    color: [230, 190, 40]

  - id: can
    shape: {type: cylinder, radius: 0.033, height: 0.12}
    pose: {x: 0.06, y: -0.08}
    mass: 0.35
    friction: 0.4
    color: [40, 110, 200]
    symmetric: true

  - id: mug
    shape: {type: mug, radius: 0.04, height: 0.10, wall: 0.005, handle: true}
    collision: hull          # the mug brings its own convex pieces
    pose: {x: 0.25, y: 0.04, yaw_deg: -30}
    mass: 0.30
    friction: 0.6
    color: [235, 235, 225]

  - id: stone
    shape: {type: superquadric, a: [0.06, 0.045, 0.035], e: [0.6, 0.8]}
    pose: {x: -0.24, y: 0.22, yaw_deg: 15}
    mass: 2.5
    friction: 0.8
    color: [100, 100, 90]
    static: true
