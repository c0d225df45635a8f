# The scripted pushes of `make demo` / `tactex demo` on the default scene (configs/scenes/tabletop.yaml).
# Format: notebooks_docs/actions-format.md. Metres; angle_deg in degrees.
format: tactex-actions/1
actions:
  # the can, from its -x side along +x
  - {type: translate, contact: [0.027, -0.08], direction: [1, 0], distance: 0.08, height: 0.04, target: can}
  # the book, on its -y face (it lies at yaw 20 deg) towards the table's far side
  - {type: translate, contact: [-0.1743, -0.0905], direction: [-0.342, 0.940], distance: 0.05, height: 0.02, target: book}
  # the mug, from its -y side along +y
  - {type: translate, contact: [0.25, 0.0], direction: [0, 1], distance: 0.06, height: 0.04, target: mug}
