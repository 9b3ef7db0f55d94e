"""A small OpenColorIO config for the view tests (tests/cli/test_view.py,
tests/python/test_py_view.py): display sRGB with the views Gamma (an ExponentTransform,
v^(1/2.2)) and Half (a MatrixTransform, 0.5 v), both from the scene_linear role, so the
tests' oracles are closed forms."""

CONFIG = """ocio_profile_version: 1
roles:
  scene_linear: linear
  default: linear
displays:
  sRGB:
    - !<View> {name: Gamma, colorspace: gamma}
    - !<View> {name: Half, colorspace: half}
active_displays: [sRGB]
active_views: [Gamma, Half]
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: gamma
    from_reference: !<ExponentTransform> {value: [2.2, 2.2, 2.2, 1], direction: inverse}
  - !<ColorSpace>
    name: half
    from_reference: !<MatrixTransform> {matrix: MATRIX}
""".replace("MATRIX", "[0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1]")
